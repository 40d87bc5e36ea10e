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

  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<Dist>> shortest_path(const W& w, NodeId s, NodeId t, const AF& arc_ok = {},
                                          const NF& node_ok = {});

 private:
  const G* g_;
  detail::Labels<Dist> fwd_, bwd_;
  detail::LazyHeap<Dist> fheap_, bheap_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <BidirectionalDigraph G, class Dist>
template <ArcWeights W, ArcFilter AF, NodeFilter NF>
std::optional<Path<Dist>> BidirectionalDijkstra<G, Dist>::shortest_path(const W& w, NodeId s,
                                                                        NodeId t, const AF& arc_ok,
                                                                        const NF& node_ok) {
  const std::size_t n = g_->num_nodes();
  detail::check_node(s, n, "source");
  detail::check_node(t, n, "target");
  fwd_.prepare(n);
  bwd_.prepare(n);
  fheap_.clear();
  bheap_.clear();
  if (s == t) return Path<Dist>{{s}, {}, Dist(0)};
  if (!node_ok(t)) return std::nullopt;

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
  if (!meet.valid()) return std::nullopt;

  Path<Dist> p = detail::extract_path(*g_, fwd_, meet);
  for (NodeId x = meet;;) {  // walk the backward tree from the meeting node to t
    const ArcId a = bwd_.parent(x);
    if (!a.valid()) break;
    p.arcs.push_back(a);
    x = g_->head(a);
    p.nodes.push_back(x);
  }
  p.cost = best;
  return p;
}

}  // namespace dynroute
