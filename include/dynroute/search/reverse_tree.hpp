// ReverseShortestPathTree: exact distances from every node *to* a target t, with the next arc to
// take, from one backward Dijkstra over the transpose. The base of k-shortest paths (Yen with a
// reverse tree, sidetrack algorithms) and of exact lower bounds for goal-directed searches.
//
// Contract
//   build(w, t) settles every node that can reach t (through arcs and nodes the filters allow).
//   distance_to_target(v) is then exact (infinity if v cannot reach t); next_arc(v) is the first
//   arc of one shortest v-t path (the tie rule of Dijkstra decides which); path_from(v) is that
//   path in forward orientation. Same checks and complexity as Dijkstra on the reverse graph.
#pragma once

#include "dynroute/graph/reverse_view.hpp"
#include "dynroute/search/dijkstra.hpp"

namespace dynroute {

template <BidirectionalDigraph G, class Dist = double>
class ReverseShortestPathTree {
 public:
  explicit ReverseShortestPathTree(const G& g) : g_(&g), rev_(g), search_(rev_) {}

  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  void build(const W& w, NodeId t, const AF& arc_ok = {}, const NF& node_ok = {}) {
    search_.grow_tree(w, t, arc_ok, node_ok);
    target_ = t;
  }

  NodeId target() const noexcept { return target_; }
  bool reaches_target(NodeId v) const noexcept { return search_.reached(v); }
  Dist distance_to_target(NodeId v) const noexcept { return search_.distance(v); }
  ArcId next_arc(NodeId v) const noexcept { return search_.parent_arc(v); }

  Path<Dist> path_from(NodeId v) const {
    detail::check_node(v, g_->num_nodes(), "path start");
    if (!reaches_target(v)) {
      throw InvalidArgument("node " + std::to_string(v.value()) + " cannot reach the target " +
                            std::to_string(target_.value()));
    }
    Path<Dist> p;
    p.cost = distance_to_target(v);
    p.nodes.push_back(v);
    for (ArcId a = next_arc(v); a.valid(); a = next_arc(g_->head(a))) {
      p.arcs.push_back(a);
      p.nodes.push_back(g_->head(a));
    }
    return p;
  }

 private:
  const G* g_;
  ReverseView<G> rev_;
  Dijkstra<ReverseView<G>, Dist> search_;
  NodeId target_ = NodeId::invalid();
};

}  // namespace dynroute
