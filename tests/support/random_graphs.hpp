// Small random digraphs with fixed seeds, and brute-force oracles, shared by tests and benchmarks.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "dynroute/graph/weighted_graph.hpp"
#include "dynroute/search/path.hpp"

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

// Every simple s-t path (as arc sequences), with its cost, by depth-first enumeration. A forbidden
// node is never entered (the source is exempt); s == t gives the empty path.
template <class AF, class NF>
std::vector<std::pair<std::int64_t, std::vector<ArcId>>> all_simple_paths(
    const WeightedGraph<std::int64_t>& wg, NodeId s, NodeId t, const AF& arc_ok,
    const NF& node_ok) {
  std::vector<std::pair<std::int64_t, std::vector<ArcId>>> out;
  if (s == t) {
    out.push_back({0, {}});
    return out;
  }
  if (!node_ok(t)) return out;
  std::vector<bool> on(wg.graph.num_nodes(), false);
  std::vector<ArcId> arcs;
  auto dfs = [&](auto&& self, NodeId u, std::int64_t cost) -> void {
    if (u == t) {
      out.push_back({cost, arcs});
      return;
    }
    on[u.index()] = true;
    for (ArcId a : wg.graph.out_arcs(u)) {
      const NodeId v = wg.graph.head(a);
      if (on[v.index()] || !arc_ok(a) || !node_ok(v)) continue;
      arcs.push_back(a);
      self(self, v, cost + wg.weight[a]);
      arcs.pop_back();
    }
    on[u.index()] = false;
  };
  dfs(dfs, s, 0);
  return out;
}

// A path from one of several sources to one of several targets, found by enumeration.
struct SegmentPath {
  std::int64_t cost;  // start offset + arcs + end offset
  NodeId source, target;
  std::vector<ArcId> arcs;
  friend bool operator<(const SegmentPath& a, const SegmentPath& b) { return a.cost < b.cost; }
};

// Every simple path from a source to a target (it may pass other endpoints on the way), by
// depth-first enumeration from each source: the definition of an edge-to-segment query. Sources
// are exempt from the node filter.
template <class AF, class NF>
std::vector<SegmentPath> all_segment_paths(const WeightedGraph<std::int64_t>& wg,
                                           const std::vector<Endpoint<std::int64_t>>& sources,
                                           const std::vector<Endpoint<std::int64_t>>& targets,
                                           const AF& arc_ok, const NF& node_ok) {
  const std::size_t n = wg.graph.num_nodes();
  std::vector<std::int64_t> end_offset(n, -1);
  std::vector<bool> is_source(n, false);
  for (const auto& e : targets) end_offset[e.node.index()] = e.offset;
  for (const auto& e : sources) is_source[e.node.index()] = true;
  std::vector<SegmentPath> out;
  std::vector<bool> on(n, false);
  std::vector<ArcId> arcs;
  for (const auto& src : sources) {
    auto dfs = [&](auto&& self, NodeId u, std::int64_t cost) -> void {
      if (end_offset[u.index()] >= 0) {
        out.push_back({cost + end_offset[u.index()], src.node, u, arcs});
      }
      on[u.index()] = true;
      for (ArcId a : wg.graph.out_arcs(u)) {
        const NodeId v = wg.graph.head(a);
        if (on[v.index()] || !arc_ok(a) || !(node_ok(v) || is_source[v.index()])) continue;
        arcs.push_back(a);
        self(self, v, cost + wg.weight[a]);
        arcs.pop_back();
      }
      on[u.index()] = false;
    };
    dfs(dfs, src.node, src.offset);
  }
  std::stable_sort(out.begin(), out.end());
  return out;
}

}  // namespace dynroute::testing
