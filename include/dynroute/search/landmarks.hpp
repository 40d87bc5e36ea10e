// Landmarks: lower bounds on shortest-path distances from a few precomputed distance arrays (ALT:
// A*, landmarks, triangle inequality), so that an A* search toward any target stays near the
// corridor between its ends.
//
// Contract
//   Landmarks<G, Dist>(g, lower, count, first) picks `count` landmarks by the farthest rule: the
//   first is the node farthest from `first` (by d(first, v) + d(v, first) over the nodes reached
//   both ways), each next one the node whose nearest landmark is farthest (same measure); a node
//   that no landmark search reached both ways is never picked. For each landmark L it stores
//   d(L, v) and d(v, L) on the metric `lower` for every node (a forward Dijkstra and a reverse
//   tree: 2 count full searches, plus one from `first`).
//   lower_bound(v, t) = max(0, max over L of d(v, L) - d(t, L) and d(L, t) - d(L, v)), the terms
//   with an unreached distance left out. For every metric w >= lower arc by arc it is at most the
//   w-distance from v to t, and potential(t) (the same, with t's distances read once) is a
//   consistent A* heuristic on every arc whose ends can both reach t. Nodes that cannot reach t
//   may get any finite bound: no s-t path passes them. So A* with potential(t) is exact for such
//   w; how much it prunes depends on how close w stays to `lower` (on a travel-time metric, use
//   free-flow times at the highest speed a vehicle may drive).
//   Checked (InvalidArgument): 1 <= count <= number of nodes, first in range, the weights (as
//   Dijkstra checks them). Fewer landmarks than asked are picked when the graph has fewer nodes
//   reached both ways; count() says how many.
//   Memory: 2 count distances per node, stored by node (one node's distances are adjacent, so a
//   bound reads one or two cache lines). Complexity: lower_bound O(count).
//   Reference: A. V. Goldberg, C. Harrelson, "Computing the shortest path: A* search meets graph
//   theory", SODA 2005.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/search/reverse_tree.hpp"

namespace dynroute {

template <BidirectionalDigraph G, class Dist = double>
class Landmarks {
 public:
  template <ArcWeights W>
  Landmarks(const G& g, const W& lower, std::size_t count, NodeId first = NodeId(0));

  std::size_t count() const noexcept { return landmarks_.size(); }
  std::span<const NodeId> nodes() const noexcept { return landmarks_; }
  Dist lower_bound(NodeId v, NodeId t) const { return potential(t)(v); }

  // A consistent A* heuristic toward t (see the contract); valid while this object lives.
  class Potential {
   public:
    Dist operator()(NodeId v) const noexcept;

   private:
    friend class Landmarks;
    const Landmarks* owner_ = nullptr;
    std::vector<Dist> from_target_;  // d(t, L) per landmark
    std::vector<Dist> to_target_;    // d(L, t) per landmark
  };
  Potential potential(NodeId t) const;

 private:
  static constexpr Dist unreached = detail::infinity<Dist>();
  // d(l, v) into forward[v] and d(v, l) into backward[v] (unreached: infinity), for every v.
  template <ArcWeights W>
  void measure_from(const W& lower, NodeId l, std::vector<Dist>& forward,
                    std::vector<Dist>& backward);
  // The node whose nearest landmark (by there and back) is farthest; invalid if none is reached.
  NodeId farthest(const std::vector<Dist>& nearest) const;

  const G* g_;
  std::size_t stride_ = 0;  // landmarks asked for: the arrays' row length
  std::vector<NodeId> landmarks_;
  std::vector<Dist> from_;  // n x stride: d(L, v), row v
  std::vector<Dist> to_;    // n x stride: d(v, L), row v
  Dijkstra<G, Dist> forward_;
  ReverseShortestPathTree<G, Dist> backward_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <BidirectionalDigraph G, class Dist>
template <ArcWeights W>
Landmarks<G, Dist>::Landmarks(const G& g, const W& lower, std::size_t count, NodeId first)
    : g_(&g), stride_(count), forward_(g), backward_(g) {
  const std::size_t n = g.num_nodes();
  if (count == 0 || count > n) {
    throw InvalidArgument("Landmarks: count " + std::to_string(count) + " is outside [1, " +
                          std::to_string(n) + "], the number of nodes");
  }
  detail::check_node(first, n, "first landmark search");
  from_.assign(n * stride_, unreached);
  to_.assign(n * stride_, unreached);
  // nearest[v]: d(L, v) + d(v, L) to v's nearest landmark so far (from `first` at the start).
  std::vector<Dist> nearest(n, unreached), forward(n), backward(n);
  measure_from(lower, first, forward, backward);
  for (std::size_t v = 0; v < n; ++v) {
    if (forward[v] != unreached && backward[v] != unreached) nearest[v] = forward[v] + backward[v];
  }
  while (landmarks_.size() < count) {
    const NodeId l = farthest(nearest);
    if (!l.valid()) break;
    const std::size_t column = landmarks_.size();
    landmarks_.push_back(l);
    measure_from(lower, l, forward, backward);
    for (std::size_t v = 0; v < n; ++v) {
      from_[v * stride_ + column] = forward[v];
      to_[v * stride_ + column] = backward[v];
      const bool both = forward[v] != unreached && backward[v] != unreached;
      nearest[v] = !both || nearest[v] == unreached
                       ? unreached  // never again a candidate
                       : std::min(nearest[v], forward[v] + backward[v]);
    }
  }
}

template <BidirectionalDigraph G, class Dist>
template <ArcWeights W>
void Landmarks<G, Dist>::measure_from(const W& lower, NodeId l, std::vector<Dist>& forward,
                                      std::vector<Dist>& backward) {
  forward_.grow_tree(lower, l);
  backward_.build(lower, l);
  for (std::size_t v = 0; v < forward.size(); ++v) {
    const NodeId x(static_cast<std::uint32_t>(v));
    forward[v] = forward_.reached(x) ? forward_.distance(x) : unreached;
    backward[v] = backward_.settled(x) ? backward_.distance_to_target(x) : unreached;
  }
}

template <BidirectionalDigraph G, class Dist>
NodeId Landmarks<G, Dist>::farthest(const std::vector<Dist>& nearest) const {
  NodeId best = NodeId::invalid();
  for (std::size_t v = 0; v < nearest.size(); ++v) {
    if (nearest[v] == unreached) continue;
    if (!best.valid() || nearest[v] > nearest[best.index()]) {
      best = NodeId(static_cast<std::uint32_t>(v));
    }
  }
  // A node already a landmark has distance 0 to it: picked again only when nothing is farther.
  if (best.valid() && nearest[best.index()] == Dist(0) &&
      std::find(landmarks_.begin(), landmarks_.end(), best) != landmarks_.end()) {
    return NodeId::invalid();
  }
  return best;
}

template <BidirectionalDigraph G, class Dist>
typename Landmarks<G, Dist>::Potential Landmarks<G, Dist>::potential(NodeId t) const {
  detail::check_node(t, g_->num_nodes(), "target");
  Potential p;
  p.owner_ = this;
  const std::size_t row = t.index() * stride_;
  p.from_target_.assign(to_.begin() + row, to_.begin() + row + count());
  p.to_target_.assign(from_.begin() + row, from_.begin() + row + count());
  return p;
}

template <BidirectionalDigraph G, class Dist>
Dist Landmarks<G, Dist>::Potential::operator()(NodeId v) const noexcept {
  const Dist* from = owner_->from_.data() + v.index() * owner_->stride_;  // d(L, v)
  const Dist* to = owner_->to_.data() + v.index() * owner_->stride_;      // d(v, L)
  Dist bound = Dist(0);
  for (std::size_t i = 0; i < from_target_.size(); ++i) {
    if (to[i] != unreached && from_target_[i] != unreached) {
      bound = std::max(bound, to[i] - from_target_[i]);
    }
    if (to_target_[i] != unreached && from[i] != unreached) {
      bound = std::max(bound, to_target_[i] - from[i]);
    }
  }
  return bound;
}

}  // namespace dynroute
