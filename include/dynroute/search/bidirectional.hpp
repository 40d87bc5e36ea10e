// Bidirectional Dijkstra: a forward search from s and a backward search from t that meet.
//
// Contract
//   Exact s-t shortest path over a BidirectionalDigraph (the backward search walks in-arcs). Stops
//   when the two smallest queue keys sum to at least the best meeting cost found. The side with the
//   smaller key advances (forward on ties). Same filters, weight checks and O(touched) reset as
//   Dijkstra, with the same node-filter rule: the source is exempt, a forbidden target is
//   unreachable. Complexity: O((m' + n') log n') over the touched part, typically about half of
//   Dijkstra's ball. Reference: Pohl, "Bi-directional search", 1971; stopping rule as in Goldberg &
//   Harrelson 2005.
#pragma once

#include <algorithm>
#include <optional>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/graph/reverse_view.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

template <BidirectionalDigraph G, class Dist = double>
class BidirectionalDijkstra {
 public:
  using distance_type = Dist;

  explicit BidirectionalDijkstra(const G& g) : g_(&g) {
    fwd_.prepare(g.num_nodes());
    bwd_.prepare(g.num_nodes());
    fheap_.reserve(g.num_nodes());
    bheap_.reserve(g.num_nodes());
  }

  // Returns whether t is reachable from s; path() then gives the path.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  bool run(const W& w, NodeId s, NodeId t, const AF& arc_ok = {}, const NF& node_ok = {});

  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<Dist>> shortest_path(const W& w, NodeId s, NodeId t, const AF& arc_ok = {},
                                          const NF& node_ok = {}) {
    if (!run(w, s, t, arc_ok, node_ok)) return std::nullopt;
    Path<Dist> p;
    path(p);
    return p;
  }

  // The path the last successful run() found, written into `out` (its memory reused).
  void path(Path<Dist>& out) const;

 private:
  const G* g_;
  NodeId meet_ = NodeId::invalid();
  Dist best_{};
  detail::Labels<Dist> fwd_, bwd_;
  detail::LazyHeap<Dist> fheap_, bheap_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <BidirectionalDigraph G, class Dist>
template <ArcWeights W, ArcFilter AF, NodeFilter NF>
bool BidirectionalDijkstra<G, Dist>::run(const W& w, NodeId s, NodeId t, const AF& arc_ok,
                                         const NF& node_ok) {
  const std::size_t n = g_->num_nodes();
  meet_ = NodeId::invalid();
  detail::check_node(s, n, "source");
  detail::check_node(t, n, "target");
  fwd_.prepare(n);
  bwd_.prepare(n);
  fheap_.clear();
  bheap_.clear();
  meet_ = NodeId::invalid();
  if (s == t) {
    fwd_.set(s, Dist(0), ArcId::invalid());
    bwd_.set(t, Dist(0), ArcId::invalid());
    meet_ = s;
    best_ = Dist(0);
    return true;
  }
  if (!node_ok(t)) return false;

  const ReverseView<G> rev(*g_);
  fwd_.set(s, Dist(0), ArcId::invalid());
  bwd_.set(t, Dist(0), ArcId::invalid());
  fheap_.push(Dist(0), s);
  bheap_.push(Dist(0), t);
  Dist best = detail::infinity<Dist>();
  NodeId meet = NodeId::invalid();

  // Settles one node on one side; relaxations that reach the other side's labels update `best`.
  auto step = [&](const auto& graph, detail::Labels<Dist>& mine, detail::LazyHeap<Dist>& heap,
                  const detail::Labels<Dist>& other) {
    const auto [key, u] = heap.pop();
    if (key > mine.dist(u)) return;  // stale
    detail::relax_out_arcs(graph, u, key, w, arc_ok, node_ok, mine, [&](NodeId v, Dist dv) {
      heap.push(dv, v);
      if (other.reached(v) && dv + other.dist(v) < best) {
        best = dv + other.dist(v);
        meet = v;
      }
    });
  };

  while (!fheap_.empty() && !bheap_.empty()) {
    const Dist kf = fheap_.top().key;
    const Dist kb = bheap_.top().key;
    if (best != detail::infinity<Dist>() && kf + kb >= best) break;
    if (kf <= kb) {
      step(*g_, fwd_, fheap_, bwd_);
    } else {
      step(rev, bwd_, bheap_, fwd_);
    }
  }
  meet_ = meet;
  best_ = best;
  return meet.valid();
}

template <BidirectionalDigraph G, class Dist>
void BidirectionalDijkstra<G, Dist>::path(Path<Dist>& out) const {
  if (!meet_.valid()) throw InvalidArgument("the last bidirectional search reached no target");
  detail::extract_path(*g_, fwd_, meet_, out);
  for (NodeId x = meet_;;) {  // walk the backward tree from the meeting node to t
    const ArcId a = bwd_.parent(x);
    if (!a.valid()) break;
    out.arcs.push_back(a);
    x = g_->head(a);
    out.nodes.push_back(x);
  }
  out.cost = best_;
}

}  // namespace dynroute
