// Internals of ksp/: paths stored end to end in a few arrays that keep their memory between
// queries, so a query object that is reused allocates nothing once its arrays have grown.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "dynroute/core/ids.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute::detail {

template <class Dist>
class PathPool {
 public:
  using Index = std::uint32_t;

  void clear() noexcept {
    nodes_.clear();
    arcs_.clear();
    prefix_.clear();
    entries_.clear();
  }
  Index size() const noexcept { return static_cast<Index>(entries_.size()); }

  // Building one path: start it, extend it arc by arc, close it.
  void start(NodeId v) {
    open_ = nodes_.size();
    push_node(v, Dist(0));
  }
  // Starts a path with the first `count` nodes of path p (and the arcs between them).
  void start_with_prefix(Index p, std::size_t count) {
    const std::size_t from = entries_[p].first;
    open_ = nodes_.size();
    for (std::size_t i = 0; i < count; ++i) {
      push_node(NodeId(nodes_[from + i]), Dist(prefix_[from + i]));
      if (i + 1 < count) arcs_.back() = ArcId(arcs_[from + i]);
    }
  }
  void extend(ArcId a, Dist weight, NodeId head) {
    arcs_.back() = a;
    push_node(head, prefix_.back() + weight);
  }
  Index close(Dist cost, std::int64_t deviation) {
    entries_.push_back({open_, nodes_.size() - open_, cost, deviation});
    return size() - 1;
  }

  std::span<const NodeId> nodes(Index p) const noexcept {
    return {nodes_.data() + entries_[p].first, entries_[p].count};
  }
  std::span<const ArcId> arcs(Index p) const noexcept {
    return {arcs_.data() + entries_[p].first, entries_[p].count - 1};
  }
  // The cost of the first i arcs of path p, summed in path order.
  Dist prefix(Index p, std::size_t i) const noexcept { return prefix_[entries_[p].first + i]; }
  Dist cost(Index p) const noexcept { return entries_[p].cost; }
  // Where p left the path it was derived from (-1 for a first path).
  std::int64_t deviation(Index p) const noexcept { return entries_[p].deviation; }
  PathView<Dist> view(Index p) const noexcept { return {nodes(p), arcs(p), cost(p)}; }

 private:
  void push_node(NodeId v, Dist prefix) {
    nodes_.push_back(v);
    arcs_.push_back(ArcId::invalid());  // the arc to the next node, set by extend()
    prefix_.push_back(prefix);
  }
  struct Entry {
    std::size_t first;
    std::size_t count;  // nodes
    Dist cost;
    std::int64_t deviation;
  };
  std::vector<NodeId> nodes_;
  std::vector<ArcId> arcs_;
  std::vector<Dist> prefix_;
  std::vector<Entry> entries_;
  std::size_t open_ = 0;
};

// Paths of a pool picked by index: a query's result, valid until that query object's next query.
// Viewed through `trim` (the identity, or SegmentGraph::trim for edge-to-segment queries).
template <class Dist>
class PooledPaths {
 public:
  using TrimFn = PathView<Dist> (*)(const void*, PathView<Dist>);

  PooledPaths() = default;
  PooledPaths(const PathPool<Dist>* pool, std::span<const std::uint32_t> ids, const void* context,
              TrimFn trim)
      : pool_(pool), ids_(ids), context_(context), trim_(trim) {}

  std::size_t size() const noexcept { return ids_.size(); }
  bool empty() const noexcept { return ids_.empty(); }
  PathView<Dist> operator[](std::size_t i) const {
    const PathView<Dist> v = pool_->view(ids_[i]);
    return trim_ == nullptr ? v : trim_(context_, v);
  }
  Dist cost(std::size_t i) const noexcept { return pool_->cost(ids_[i]); }

 private:
  const PathPool<Dist>* pool_ = nullptr;
  std::span<const std::uint32_t> ids_;
  const void* context_ = nullptr;
  TrimFn trim_ = nullptr;
};

}  // namespace dynroute::detail
