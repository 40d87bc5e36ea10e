// Dijkstra: single-source shortest paths as a reusable query object.
//
// Contract
//   Computes exact shortest-path distances from a source over a Digraph and an ArcWeights metric.
//   run(w, s, t) stops as soon as t is settled; grow_tree(w, s) settles everything reachable (or
//   everything within `bound`). Arc and node filters remove parts of the graph for one query: an
//   arc whose filter says false is never relaxed; a node whose filter says false is never entered
//   (the source is exempt, so a forbidden target is unreachable). Checked (InvalidArgument):
//   source/target ids in range; every weight the search reads is >= 0 and not NaN (negative or NaN
//   throws, naming the arc and value). An arc weighted +infinity is unusable. Not checked: that the
//   metric covers every arc id (an ArcArray must have num_arcs() entries). Ties: equal keys are
//   settled in increasing node id, so results are deterministic. Complexity: O((m' + n') log n')
//   for the n' nodes and m' arcs touched; the query object keeps its arrays between queries and
//   resets them in O(n'), never O(n). Reference: E. W. Dijkstra, "A note on two problems in
//   connexion with graphs", 1959.
#pragma once

#include <optional>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

template <Digraph G, class Dist = double>
class Dijkstra {
 public:
  using distance_type = Dist;

  // Allocates the scratch arrays once, here, so queries never allocate them.
  explicit Dijkstra(const G& g) : g_(&g) {
    labels_.prepare(g.num_nodes());
    heap_.reserve(g.num_nodes());
  }

  // Searches from s until t is settled; returns whether t is reachable.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  bool run(const W& w, NodeId s, NodeId t, const AF& arc_ok = {}, const NF& node_ok = {}) {
    detail::check_node(s, g_->num_nodes(), "source");
    detail::check_node(t, g_->num_nodes(), "target");
    return detail::label_setting(*g_, labels_, heap_, w, s, t, arc_ok, node_ok,
                                 detail::ZeroPotential{}, detail::infinity<Dist>());
  }

  // Settles every node reachable from s whose distance is <= bound.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  void grow_tree(const W& w, NodeId s, const AF& arc_ok = {}, const NF& node_ok = {},
                 Dist bound = detail::infinity<Dist>()) {
    detail::label_setting(*g_, labels_, heap_, w, s, NodeId::invalid(), arc_ok, node_ok,
                          detail::ZeroPotential{}, bound);
  }

  // The shortest s-t path, or nullopt if t is unreachable.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<Dist>> shortest_path(const W& w, NodeId s, NodeId t, const AF& arc_ok = {},
                                          const NF& node_ok = {}) {
    if (!run(w, s, t, arc_ok, node_ok)) return std::nullopt;
    return detail::extract_path(*g_, labels_, t);
  }

  // Results of the last query. After run(), only the target's label is guaranteed final; after
  // grow_tree(), every reached node's label is.
  bool reached(NodeId v) const noexcept { return labels_.size() > v.index() && labels_.reached(v); }
  Dist distance(NodeId v) const noexcept {
    return reached(v) ? labels_.dist(v) : detail::infinity<Dist>();
  }
  ArcId parent_arc(NodeId v) const noexcept {
    return reached(v) ? labels_.parent(v) : ArcId::invalid();
  }
  Path<Dist> path_to(NodeId v) const {
    detail::check_node(v, g_->num_nodes(), "path end");
    if (!reached(v)) {
      throw InvalidArgument("node " + std::to_string(v.value()) +
                            " was not reached by the last search");
    }
    return detail::extract_path(*g_, labels_, v);
  }
  // Nodes whose labels the last query set, in the order they were first reached.
  const std::vector<NodeId>& touched_nodes() const noexcept { return labels_.touched(); }
  const G& graph() const noexcept { return *g_; }

 private:
  const G* g_;
  detail::Labels<Dist> labels_;
  detail::LazyHeap<Dist> heap_;
};

// One-off convenience: builds a query object for a single search.
template <class Dist = double, Digraph G, ArcWeights W>
std::optional<Path<Dist>> shortest_path(const G& g, const W& w, NodeId s, NodeId t) {
  Dijkstra<G, Dist> q(g);
  return q.shortest_path(w, s, t);
}

}  // namespace dynroute
