// What a k-shortest-paths query answers: the owning KShortestPaths, the KShortestPathsView a
// query returns, the loop key SameNode and the per-query statistics. The query and its contract
// are in ksp/k_shortest_paths.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "dynroute/core/ids.hpp"
#include "dynroute/ksp/detail/path_pool.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

template <class Dist>
struct KShortestPaths {
  std::vector<Path<Dist>> paths;  // in non-decreasing cost
  std::vector<Dist> costs;        // costs[i] == paths[i].cost
  friend bool operator==(const KShortestPaths&, const KShortestPaths&) = default;
};

// The paths of one query, as views into the query object (valid until its next query).
template <class Dist>
class KShortestPathsView {
 public:
  KShortestPathsView() = default;
  explicit KShortestPathsView(detail::PooledPaths<Dist> paths) : paths_(paths) {}
  std::size_t size() const noexcept { return paths_.size(); }
  bool empty() const noexcept { return paths_.empty(); }
  PathView<Dist> operator[](std::size_t i) const { return paths_[i]; }
  Dist cost(std::size_t i) const noexcept { return paths_.cost(i); }
  KShortestPaths<Dist> to_owned() const {
    KShortestPaths<Dist> out;
    for (std::size_t i = 0; i < size(); ++i) {
      out.paths.push_back((*this)[i].to_path());
      out.costs.push_back(cost(i));
    }
    return out;
  }

 private:
  detail::PooledPaths<Dist> paths_;
};

// The identity on node ids: paths are simple in the graph itself.
struct SameNode {
  std::uint32_t operator()(NodeId v) const noexcept { return v.value(); }
};

// Counters for benchmarks and tuning.
struct KShortestPathsStats {
  std::size_t sidetracks = 0;        // entered in the heap
  std::size_t requeued = 0;          // put back in the heap with a tighter bound
  std::size_t resolved_by_tree = 0;  // exact without a search
  std::size_t resolved_by_search = 0;
  std::size_t search_nodes = 0;   // nodes labelled by the resolving searches
  std::size_t tree_nodes = 0;     // nodes the reverse tree settled
  std::size_t forward_nodes = 0;  // nodes the first (forward) search labelled
};

}  // namespace dynroute
