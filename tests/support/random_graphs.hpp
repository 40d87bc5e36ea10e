// Small random digraphs with fixed seeds, and brute-force oracles, shared by tests and benchmarks.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "dynroute/graph/weighted_graph.hpp"

namespace dynroute::testing {

struct RandomGraphSpec {
  std::size_t min_nodes = 1;
  std::size_t max_nodes = 8;
  double arcs_per_node = 2.0;    // expected
  std::uint32_t max_weight = 9;  // weights uniform in [0, max_weight]: zeros and ties are common
};

// A random multigraph (parallel arcs and self-loops allowed) with integer weights.
inline WeightedGraph<std::int64_t> random_graph(std::mt19937_64& rng,
                                                const RandomGraphSpec& spec = {}) {
  std::uniform_int_distribution<std::size_t> nodes(spec.min_nodes, spec.max_nodes);
  const std::size_t n = nodes(rng);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::uniform_int_distribution<std::int64_t> weight(0, spec.max_weight);
  std::poisson_distribution<std::size_t> count(spec.arcs_per_node * static_cast<double>(n));
  const std::size_t m = count(rng);
  std::vector<ArcEnds> arcs;
  std::vector<std::int64_t> w;
  for (std::size_t i = 0; i < m; ++i) {
    arcs.push_back({NodeId(static_cast<std::uint32_t>(pick(rng))),
                    NodeId(static_cast<std::uint32_t>(pick(rng)))});
    w.push_back(weight(rng));
  }
  return make_weighted_graph<std::int64_t>(n, arcs, w);
}

inline constexpr std::int64_t unreachable = std::numeric_limits<std::int64_t>::max();

// All-pairs distances by Floyd-Warshall over the arcs and nodes the predicates allow. A forbidden
// node is never entered, but a path may start at it (as in dynroute's searches).
template <class W, class ArcOk, class NodeOk>
std::vector<std::vector<std::int64_t>> floyd_warshall(const StaticDigraph& g, const W& w,
                                                      ArcOk arc_ok, NodeOk node_ok) {
  const std::size_t n = g.num_nodes();
  std::vector<std::vector<std::int64_t>> d(n, std::vector<std::int64_t>(n, unreachable));
  for (std::size_t v = 0; v < n; ++v) d[v][v] = 0;
  for (std::uint32_t a = 0; a < g.num_arcs(); ++a) {
    const ArcId arc(a);
    if (!arc_ok(arc) || !node_ok(g.head(arc))) continue;
    auto& slot = d[g.tail(arc).index()][g.head(arc).index()];
    slot = std::min<std::int64_t>(slot, static_cast<std::int64_t>(w(arc)));
  }
  // Intermediate nodes must be enterable; the start row keeps its own forbidden source.
  for (std::size_t k = 0; k < n; ++k) {
    if (!node_ok(NodeId(static_cast<std::uint32_t>(k)))) continue;
    for (std::size_t i = 0; i < n; ++i) {
      if (d[i][k] == unreachable) continue;
      for (std::size_t j = 0; j < n; ++j) {
        if (d[k][j] == unreachable) continue;
        d[i][j] = std::min(d[i][j], d[i][k] + d[k][j]);
      }
    }
  }
  return d;
}

// Single-source distances by Bellman-Ford (a second, independent oracle).
template <class W>
std::vector<std::int64_t> bellman_ford(const StaticDigraph& g, const W& w, NodeId s) {
  std::vector<std::int64_t> d(g.num_nodes(), unreachable);
  d[s.index()] = 0;
  for (std::size_t round = 0; round + 1 < g.num_nodes() + 1; ++round) {
    bool changed = false;
    for (std::uint32_t a = 0; a < g.num_arcs(); ++a) {
      const ArcId arc(a);
      const auto du = d[g.tail(arc).index()];
      if (du == unreachable) continue;
      const auto dv = du + static_cast<std::int64_t>(w(arc));
      if (dv < d[g.head(arc).index()]) {
        d[g.head(arc).index()] = dv;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return d;
}

}  // namespace dynroute::testing
