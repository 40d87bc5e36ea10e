// A*: goal-directed shortest path search as a reusable query object.
//
// Contract
//   Exact s-t shortest path when the heuristic h is consistent: h(t) == 0 and
//   h(u) <= w(u,v) + h(v) for every arc (which implies admissible, h(u) <= dist(u, t)). Consistency
//   is the caller's promise and is not checked; an inconsistent h can return a longer path. Same
//   filters, weight checks, tie rule, metric convention (passed per query) and O(touched) reset
//   as Dijkstra. Complexity: at most
//   Dijkstra's; fewer nodes settled the tighter h is. Reference: Hart, Nilsson, Raphael, "A Formal
//   Basis for the Heuristic Determination of Minimum Cost Paths", 1968. For SUMO turn graphs see
//   straight_line_heuristic in road/heuristics.hpp.
#pragma once

#include <concepts>
#include <optional>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

// A lower bound on the remaining distance from a node to the (fixed) target.
template <class H>
concept NodePotential = std::invocable<const H&, NodeId> &&
    std::is_arithmetic_v<std::remove_cvref_t<std::invoke_result_t<const H&, NodeId>>>;

template <Digraph G, class Dist = double>
class AStar {
 public:
  using distance_type = Dist;

  // Allocates the scratch arrays once, here, so queries never allocate them.
  explicit AStar(const G& g) : g_(&g) {
    labels_.prepare(g.num_nodes());
    heap_.reserve(g.num_nodes());
  }

  // Searches from s until t is settled; returns whether t is reachable.
  template <ArcWeights W, NodePotential H, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  // With a bound: gives up (returns false) once every path left costs more than `bound`.
  bool run(const W& w, const H& h, NodeId s, NodeId t, const AF& arc_ok = {},
           const NF& node_ok = {}, Dist bound = detail::infinity<Dist>()) {
    target_ = NodeId::invalid();
    stopped_at_ = detail::infinity<Dist>();
    detail::check_node(s, g_->num_nodes(), "source");
    detail::check_node(t, g_->num_nodes(), "target");
    detail::begin_search(*g_, labels_, heap_);
    labels_.set(s, Dist(0), ArcId::invalid());
    heap_.push(static_cast<Dist>(h(s)), s);
    bool found = false;
    detail::settle_until(*g_, labels_, heap_, w, arc_ok, node_ok, h, [&](NodeId u, Dist du) {
      if (du + static_cast<Dist>(h(u)) > bound) {  // every path left costs more
        stopped_at_ = du + static_cast<Dist>(h(u));
        return true;
      }
      found = u == t;
      return found;
    });
    if (found) target_ = t;
    return found;
  }

  template <ArcWeights W, NodePotential H, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<Dist>> shortest_path(const W& w, const H& h, NodeId s, NodeId t,
                                          const AF& arc_ok = {}, const NF& node_ok = {}) {
    if (!run(w, h, s, t, arc_ok, node_ok)) return std::nullopt;
    return detail::extract_path(*g_, labels_, t);
  }

  // The path the last successful run() found, written into `out` (its memory reused).
  void path(Path<Dist>& out) const {
    if (!target_.valid()) throw InvalidArgument("the last A* search reached no target");
    detail::extract_path(*g_, labels_, target_, out);
  }

  // Nodes the last query labelled (a measure of how well h directs the search).
  std::size_t touched_count() const noexcept { return labels_.touched().size(); }
  // After a run() that gave up at its bound: a lower bound (above the bound) on the cost of
  // every s-t path; infinity if the last run did not stop at its bound.
  Dist stopped_at() const noexcept { return stopped_at_; }

 private:
  const G* g_;
  NodeId target_ = NodeId::invalid();
  Dist stopped_at_ = detail::infinity<Dist>();
  detail::Labels<Dist> labels_;
  detail::LazyHeap<Dist> heap_;
};

}  // namespace dynroute
