// Random reachable origin-destination pairs, drawn reproducibly: what benchmarks of repeated
// queries (bench/, dynroute-ksp --repeat) use, so the same seed gives the same pairs everywhere.
//
// Contract
//   random_reachable_pairs(g, w, count, seed) draws s and t uniformly from the node ids with
//   std::mt19937_64(seed) (s first, then t, by std::uniform_int_distribution<std::uint32_t> over
//   [0, n - 1]), keeps the pair when s != t and t is reachable from s under w, and stops at
//   `count` pairs. Throws InvalidArgument if the graph has fewer than two nodes, or when 1000 *
//   count + 10^6 draws gave fewer pairs (a graph with almost no reachable pairs). Each draw costs
//   one Dijkstra.
#pragma once

#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/dijkstra.hpp"

namespace dynroute {

template <Digraph G, ArcWeights W>
std::vector<std::pair<NodeId, NodeId>> random_reachable_pairs(const G& g, const W& w,
                                                              std::size_t count,
                                                              std::uint64_t seed) {
  if (g.num_nodes() < 2) {
    throw InvalidArgument("random_reachable_pairs: the graph has " + std::to_string(g.num_nodes()) +
                          " nodes; need at least two");
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::uint32_t> pick(0,
                                                    static_cast<std::uint32_t>(g.num_nodes() - 1));
  Dijkstra<G, distance_for_t<W>> search(g);
  std::vector<std::pair<NodeId, NodeId>> pairs;
  const std::size_t max_draws = 1000 * count + 1000000;
  for (std::size_t draws = 0; pairs.size() < count; ++draws) {
    if (draws >= max_draws) {
      throw InvalidArgument("random_reachable_pairs: " + std::to_string(draws) +
                            " draws gave only " + std::to_string(pairs.size()) + " of " +
                            std::to_string(count) + " reachable pairs");
    }
    const NodeId s(pick(rng));
    const NodeId t(pick(rng));
    if (s != t && search.run(w, s, t)) pairs.emplace_back(s, t);
  }
  return pairs;
}

}  // namespace dynroute
