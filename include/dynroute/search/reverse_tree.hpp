// ReverseShortestPathTree: exact distances from nodes *to* a target t, with the next arc to take,
// from a backward Dijkstra over the transpose, grown in full or only as far as needed. The base of
// k-shortest paths (Yen with a reverse tree, sidetrack algorithms) and of exact lower bounds for
// goal-directed searches.
//
// Contract
//   build(w, t) settles every node that can reach t (through arcs and nodes the filters allow).
//   Incremental use: start(w, t) settles nothing but t's label; settle(w, v) grows the same search
//   until v is settled or no node is left (pass the same metric and filters as to start()).
//   Several targets: start(w, targets) roots the tree at every target with its end offset (the
//   cost still to come there), so distance_to_target(v) is min over targets of dist(v, t) + offset
//   and path_from(v) ends at the target that attains it. Targets are labelled whatever the node
//   filter says (as start(w, t) labels t); a caller that forbids a target leaves it out.
//   Metric convention as in Dijkstra: passed per query (start, settle), never bound.
//   For a settled node v, distance_to_target(v) is exact and next_arc(v) is the first arc of one
//   shortest v-t path (Dijkstra's tie rule decides which); path_from(v) is that path in forward
//   orientation (every node on it is settled too). radius() is a lower bound on the distance of
//   every node not settled yet (infinity once the search is complete).
//   Guided growth (A* on the transpose): start(w, t, ...) and settle may take a potential p with
//   p(v) a lower bound on dist(s, v) from some fixed node s that is consistent (p(u) <= p(x) +
//   w(x,u) for every arc x->u); pass the same one to every call. Nodes are then settled in order
//   of distance + p, so the tree grows along the cheap s-t corridor first, distances of settled
//   nodes are still exact (floating-point metrics: up to rounding; a settled label is never
//   rewritten), and radius() bounds distance + p of every node not settled (so
//   max(0, radius() - p(v)) bounds v's distance). settle(..., key_limit) also stops once every
//   node left has distance + p above key_limit.
//   Same checks as Dijkstra on the reverse graph; reset costs O(nodes touched).
#pragma once

#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "dynroute/graph/reverse_view.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

template <BidirectionalDigraph G, class Dist = double>
class ReverseShortestPathTree {
 public:
  explicit ReverseShortestPathTree(const G& g) : g_(&g), rev_(g) {
    labels_.prepare(g.num_nodes());
    settled_.assign(g.num_nodes(), 0);
    heap_.reserve(g.num_nodes());
  }

  // The whole tree: every node that can reach t.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  void build(const W& w, NodeId t, const AF& arc_ok = {}, const NF& node_ok = {}) {
    start(w, t, arc_ok, node_ok);
    settle(w, NodeId::invalid(), arc_ok, node_ok);
  }

  // Begins a search toward t that settle() grows on demand.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll,
            class P = detail::ZeroPotential>
  void start(const W&, NodeId t, const AF& = {}, const NF& = {}, const P& potential = {}) {
    detail::check_node(t, g_->num_nodes(), "target");
    begin();
    labels_.set(t, Dist(0), ArcId::invalid());
    heap_.push(static_cast<Dist>(potential(t)), t);
    target_ = t;
  }

  // Begins a search toward the nearest of several targets, each with its end offset.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  void start(const W&, std::span<const Endpoint<Dist>> targets, const AF& = {}, const NF& = {}) {
    begin();
    // The tree's sources are the query's targets.
    try {
      detail::seed_sources(g_->num_nodes(), labels_, heap_, targets, detail::ZeroPotential{});
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("target set: ") + e.what());
    }
    target_ = targets.empty() ? NodeId::invalid() : targets.front().node;
  }

  // Grows the search until v is settled (v invalid: until it is complete), or until the next
  // node's distance + potential exceeds key_limit. Returns settled(v).
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll,
            class P = detail::ZeroPotential>
  bool settle(const W& w, NodeId v, const AF& arc_ok = {}, const NF& node_ok = {},
              const P& potential = {}, Dist key_limit = detail::infinity<Dist>());

  // The (first) target of the last start().
  NodeId target() const noexcept { return target_; }
  bool settled(NodeId v) const noexcept { return settled_[v.index()] != 0; }
  bool complete() const noexcept { return heap_.empty(); }
  // Nodes settled since the last start().
  std::size_t settled_count() const noexcept { return settled_count_; }
  Dist radius() const noexcept {
    return heap_.empty() ? detail::infinity<Dist>() : heap_.top().key;
  }

  // For settled nodes (after build(): every node that can reach t).
  bool reaches_target(NodeId v) const noexcept { return settled(v); }
  Dist distance_to_target(NodeId v) const noexcept {
    return settled(v) ? labels_.dist(v) : detail::infinity<Dist>();
  }
  ArcId next_arc(NodeId v) const noexcept {
    return settled(v) ? labels_.parent(v) : ArcId::invalid();
  }
  Path<Dist> path_from(NodeId v) const {
    Path<Dist> p;
    path_from(v, p);
    return p;
  }
  // The same, written into `out` (its memory reused).
  void path_from(NodeId v, Path<Dist>& out) const;

 private:
  void begin() {
    for (NodeId v : labels_.touched()) settled_[v.index()] = 0;
    labels_.prepare(g_->num_nodes());
    heap_.clear();
    settled_count_ = 0;
  }

  const G* g_;
  ReverseView<G> rev_;
  detail::Labels<Dist> labels_;
  detail::LazyHeap<Dist> heap_;
  std::vector<std::uint8_t> settled_;
  NodeId target_ = NodeId::invalid();
  std::size_t settled_count_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <BidirectionalDigraph G, class Dist>
template <ArcWeights W, ArcFilter AF, NodeFilter NF, class P>
bool ReverseShortestPathTree<G, Dist>::settle(const W& w, NodeId v, const AF& arc_ok,
                                              const NF& node_ok, const P& potential,
                                              Dist key_limit) {
  if (v.valid()) detail::check_node(v, g_->num_nodes(), "node");
  // key(x) = distance + potential; without a potential no addition (x + 0.0 is not free).
  auto key_of = [&](NodeId x, Dist dx) {
    if constexpr (std::is_same_v<P, detail::ZeroPotential>) {
      return dx;
    } else {
      return dx + static_cast<Dist>(potential(x));
    }
  };
  while (!heap_.empty() && !(v.valid() && settled(v)) && !(heap_.top().key > key_limit)) {
    const auto [key, u] = heap_.pop();
    const Dist du = labels_.dist(u);
    if (settled(u) || key > key_of(u, du)) continue;  // stale entry
    settled_[u.index()] = 1;
    ++settled_count_;
    // A settled label is final; with a potential, rounding could otherwise lower one by an ulp
    // on an equal-cost path and redirect its arc into a cycle.
    auto open = [&](NodeId x) { return !settled(x) && node_ok(x); };
    detail::relax_out_arcs(rev_, u, du, w, arc_ok, open, labels_,
                           [&](NodeId x, Dist dx) { heap_.push(key_of(x, dx), x); });
  }
  return v.valid() && settled(v);
}

template <BidirectionalDigraph G, class Dist>
void ReverseShortestPathTree<G, Dist>::path_from(NodeId v, Path<Dist>& p) const {
  detail::check_node(v, g_->num_nodes(), "path start");
  if (!settled(v)) {
    throw InvalidArgument("node " + to_string(v) + " cannot reach the target " +
                          to_string(target_) + " (or is not settled yet)");
  }
  p.nodes.clear();
  p.arcs.clear();
  p.cost = distance_to_target(v);
  p.nodes.push_back(v);
  for (ArcId a = next_arc(v); a.valid(); a = next_arc(g_->head(a))) {
    p.arcs.push_back(a);
    p.nodes.push_back(g_->head(a));
  }
}

}  // namespace dynroute
