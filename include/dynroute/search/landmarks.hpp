// Landmarks: lower bounds on shortest-path distances from a few precomputed distance arrays (ALT:
// A*, landmarks, triangle inequality), so that an A* search toward any target stays near the
// corridor between its ends.
//
// Contract
//   Landmarks<G, Dist>(g, lower, count, first) picks `count` landmarks by the farthest rule: the
//   first is the node farthest from `first` by d(first, v) + d(v, first), each next one the node
//   whose nearest landmark is farthest by the same measure (ties: the lowest id), never one
//   picked before. Only nodes reached both ways from `first` and every landmark are candidates:
//   landmarks come from first's strongly connected component, and fewer than `count` are picked
//   when it has fewer nodes (count() says how many). For each landmark L it stores
//   d(L, v) and d(v, L) on the metric `lower` for every node (a forward Dijkstra and a reverse
//   tree: 2 count full searches, plus one from `first`).
//   lower_bound(v, t) = max(0, max over L of d(v, L) - d(t, L) and d(L, t) - d(L, v)), the terms
//   with an unreached distance left out. For every metric w >= lower arc by arc it is at most the
//   w-distance from v to t, and potential(t) (the same, with t's distances read once) is a
//   consistent A* heuristic on every arc whose ends can both reach t. Nodes that cannot reach t
//   may get any finite bound: no s-t path passes them. So A* with potential(t) is exact for such
//   w; how much it prunes depends on how close w stays to `lower` (on a travel-time metric, use
//   free-flow times at the highest speed a vehicle may drive).
//   Dist is signed or floating (a difference of distances must be able to go below 0); with
//   floating distances the bounds hold up to rounding.
//   Checked (InvalidArgument): 1 <= count <= number of nodes, first, v and t in range, the
//   weights (as Dijkstra checks them); a potential's own calls are not checked (noexcept).
//   Memory: 2 count distances per node (plus one Dijkstra's and one reverse tree's scratch), stored
//   by node (one node's distances are adjacent, so a bound reads one or two cache lines).
//   Complexity: lower_bound O(count). Reference: A. V. Goldberg, C. Harrelson, "Computing the
//   shortest path: A* search meets graph theory", SODA 2005.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/search/reverse_tree.hpp"

namespace dynroute {

template <BidirectionalDigraph G, class Dist = double>
class Landmarks {
  static_assert(std::is_signed_v<Dist> || std::is_floating_point_v<Dist>,
                "Landmarks: Dist must be signed or floating: bounds are differences of distances");

 public:
  template <ArcWeights W>
  Landmarks(const G& g, const W& lower, std::size_t count, NodeId first = NodeId(0));

  std::size_t count() const noexcept { return landmarks_.size(); }
  std::span<const NodeId> nodes() const noexcept { return landmarks_; }
  Dist lower_bound(NodeId v, NodeId t) const {
    detail::check_node(v, g_->num_nodes(), "node");
    return potential(t)(v);
  }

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
  // The candidate whose nearest landmark (by there and back) is farthest; invalid if none is left.
  static NodeId farthest(const std::vector<Dist>& nearest);
  // a + b, or unreached if either is or the sum would not fit.
  static Dist round_trip(Dist a, Dist b) noexcept {
    if (a == unreached || b == unreached) return unreached;
    if constexpr (std::is_integral_v<Dist>) {
      if (a > unreached - b) return unreached;
    }
    return a + b;
  }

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
  for (std::size_t v = 0; v < n; ++v) nearest[v] = round_trip(forward[v], backward[v]);
  while (landmarks_.size() < count) {
    const NodeId l = farthest(nearest);
    if (!l.valid()) break;
    const std::size_t column = landmarks_.size();
    landmarks_.push_back(l);
    measure_from(lower, l, forward, backward);
    for (std::size_t v = 0; v < n; ++v) {
      from_[v * stride_ + column] = forward[v];
      to_[v * stride_ + column] = backward[v];
      const Dist there_and_back = round_trip(forward[v], backward[v]);
      nearest[v] = there_and_back == unreached || nearest[v] == unreached
                       ? unreached  // no longer a candidate
                       : std::min(nearest[v], there_and_back);
    }
    nearest[l.index()] = unreached;  // never picked twice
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
NodeId Landmarks<G, Dist>::farthest(const std::vector<Dist>& nearest) {
  NodeId best = NodeId::invalid();
  for (std::size_t v = 0; v < nearest.size(); ++v) {
    if (nearest[v] == unreached) continue;
    if (!best.valid() || nearest[v] > nearest[best.index()]) {
      best = NodeId(static_cast<std::uint32_t>(v));
    }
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
