// Decodes fuzzer bytes into a small weighted multigraph (self-loops and parallel arcs allowed,
// zero weights and ties common) and a query on it, for the invariant harnesses.
#pragma once

#include <cstdint>
#include <vector>

#include "dynroute/graph/weighted_graph.hpp"
#include "fuzz/fuzz_support.hpp"

namespace dynroute::fuzz {

struct SmallQuery {
  WeightedGraph<std::int64_t> wg;
  NodeId s, t;
  std::size_t k = 1;
  std::vector<bool> node_ok;  // the node filter (the source is exempt by contract)
};

// Layout: nodes (1..8), k (1..16), s, t, a byte of forbidden-node bits, then three bytes per arc
// (tail, head, weight 0..15), at most 28 arcs.
inline SmallQuery decode_small_query(Bytes& in, std::int64_t max_weight = 15) {
  SmallQuery q;
  const std::uint32_t n = 1 + in.below(8);
  q.k = 1 + in.below(16);
  q.s = NodeId(in.below(n));
  q.t = NodeId(in.below(n));
  const std::uint8_t forbidden = in.byte();
  q.node_ok.assign(n, true);
  for (std::uint32_t v = 0; v < n; ++v) q.node_ok[v] = (forbidden >> v & 1u) == 0;
  std::vector<ArcEnds> arcs;
  std::vector<std::int64_t> weights;
  while (!in.empty() && arcs.size() < 28) {
    const NodeId tail(in.below(n)), head(in.below(n));
    arcs.push_back({tail, head});
    weights.push_back(in.below(static_cast<std::uint32_t>(max_weight + 1)));
  }
  q.wg = make_weighted_graph<std::int64_t>(n, arcs, weights);
  return q;
}

// A returned path is a chain of arcs from s to t in the graph, simple, allowed by the node filter
// (s exempt), costing the sum of its weights.
template <class PathLike>
void check_path(const SmallQuery& q, const PathLike& p) {
  const auto& g = q.wg.graph;
  FUZZ_CHECK(p.nodes.size() == p.arcs.size() + 1);
  FUZZ_CHECK(p.nodes.front() == q.s && p.nodes.back() == q.t);
  std::vector<bool> seen(g.num_nodes(), false);
  for (NodeId v : p.nodes) {
    FUZZ_CHECK(!seen[v.index()]);
    seen[v.index()] = true;
  }
  std::int64_t sum = 0;
  for (std::size_t j = 0; j < p.arcs.size(); ++j) {
    FUZZ_CHECK(g.tail(p.arcs[j]) == p.nodes[j] && g.head(p.arcs[j]) == p.nodes[j + 1]);
    FUZZ_CHECK(q.node_ok[p.nodes[j + 1].index()]);
    sum += q.wg.weight[p.arcs[j]];
  }
  FUZZ_CHECK(sum == p.cost);
}

}  // namespace dynroute::fuzz
