// Yen's algorithm as in the textbook: the reference that the fast k-shortest paths are measured
// and checked against. Not for production use on large graphs.
//
// Contract
//   The first k simple s-t paths in non-decreasing cost, the same set of costs as
//   k_shortest_paths(). For the i-th path and every spur node on it, one Dijkstra from the spur
//   node with the root's nodes removed and the arcs that earlier paths with the same root take
//   there blocked (Yen 1971). Candidates are kept once (by arc sequence) in a heap ordered by
//   (cost, node sequence, arc sequence).
//   An optional deadline stops the run between spur searches: the result then has
//   timed_out == true and the paths found so far (a benchmark reports "> cap").
//   Checked: k >= 1, ids in range, weights as in Dijkstra.
//   Complexity: O(k * len * (m + n log n)).
//   Reference: J. Y. Yen, "Finding the k shortest loopless paths in a network", 1971.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <optional>
#include <set>
#include <vector>

#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/dijkstra.hpp"

namespace dynroute {

template <class Dist>
struct YenResult : KShortestPaths<Dist> {
  bool timed_out = false;
};

namespace detail {

// The candidate that deviates from `prev` at its i-th node (the spur node): prev's first i arcs,
// then the shortest spur path that avoids the root's nodes and every arc an accepted path with
// the same root takes at the spur node.
template <class G, class W, class Dist>
std::optional<Path<Dist>> yen_spur_candidate(Dijkstra<G, Dist>& search, const W& w, NodeId t,
                                             const std::vector<Path<Dist>>& accepted, std::size_t i,
                                             Dist root_cost, std::vector<bool>& blocked_node) {
  const Path<Dist>& prev = accepted.back();
  std::vector<ArcId> blocked_arcs;
  for (const Path<Dist>& p : accepted) {
    if (p.arcs.size() > i && std::equal(p.arcs.begin(), p.arcs.begin() + i, prev.arcs.begin())) {
      blocked_arcs.push_back(p.arcs[i]);
    }
  }
  for (std::size_t j = 0; j < i; ++j) blocked_node[prev.nodes[j].index()] = true;
  const auto arc_ok = [&](ArcId a) {
    return std::find(blocked_arcs.begin(), blocked_arcs.end(), a) == blocked_arcs.end();
  };
  const auto node_ok = [&](NodeId v) { return !blocked_node[v.index()]; };
  auto spur_path = search.shortest_path(w, prev.nodes[i], t, arc_ok, node_ok);
  for (std::size_t j = 0; j < i; ++j) blocked_node[prev.nodes[j].index()] = false;
  if (!spur_path) return std::nullopt;
  Path<Dist> cand;
  cand.nodes.assign(prev.nodes.begin(), prev.nodes.begin() + static_cast<std::ptrdiff_t>(i));
  cand.arcs.assign(prev.arcs.begin(), prev.arcs.begin() + static_cast<std::ptrdiff_t>(i));
  cand.nodes.insert(cand.nodes.end(), spur_path->nodes.begin(), spur_path->nodes.end());
  cand.arcs.insert(cand.arcs.end(), spur_path->arcs.begin(), spur_path->arcs.end());
  cand.cost = root_cost + spur_path->cost;
  return cand;
}

}  // namespace detail

template <Digraph G, ArcWeights W>
YenResult<distance_for_t<W>> yen_k_shortest_paths(
    const G& g, const W& w, NodeId s, NodeId t, std::size_t k,
    std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt) {
  using Dist = distance_for_t<W>;
  if (k == 0) throw InvalidArgument("yen_k_shortest_paths: k is 0; ask for at least one path");
  YenResult<Dist> out;
  Dijkstra<G, Dist> search(g);
  auto first = search.shortest_path(w, s, t);
  if (!first) return out;
  if (s == t) {
    out.paths.push_back(*first);
    out.costs.push_back(first->cost);
    return out;
  }
  const auto later = [](const Path<Dist>& a, const Path<Dist>& b) {
    if (a.cost != b.cost) return a.cost > b.cost;
    if (a.nodes != b.nodes) return b.nodes < a.nodes;
    return b.arcs < a.arcs;
  };
  std::vector<Path<Dist>> heap;
  std::set<std::vector<ArcId>> seen{first->arcs};
  std::vector<bool> blocked_node(g.num_nodes(), false);
  out.paths.push_back(std::move(*first));
  while (out.paths.size() < k) {
    Dist root_cost = Dist(0);
    for (std::size_t i = 0; i + 1 < out.paths.back().nodes.size(); ++i) {
      if (deadline && std::chrono::steady_clock::now() > *deadline) {
        out.timed_out = true;
        break;
      }
      auto cand = detail::yen_spur_candidate(search, w, t, out.paths, i, root_cost, blocked_node);
      if (cand && seen.insert(cand->arcs).second) {
        heap.push_back(std::move(*cand));
        std::push_heap(heap.begin(), heap.end(), later);
      }
      root_cost += static_cast<Dist>(w(out.paths.back().arcs[i]));
    }
    if (out.timed_out || heap.empty()) break;
    std::pop_heap(heap.begin(), heap.end(), later);
    out.paths.push_back(std::move(heap.back()));
    heap.pop_back();
  }
  for (const auto& p : out.paths) out.costs.push_back(p.cost);
  return out;
}

}  // namespace dynroute
