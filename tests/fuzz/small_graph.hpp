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
  ArcArray<std::int64_t> length;  // a second metric (alternatives' similarity)
  NodeId s, t;
  std::size_t k = 1;
  std::vector<bool> node_ok;  // the node filter (the source is exempt by contract)
  std::vector<bool> arc_ok;   // the arc filter
  bool distinct_costs = false;
};

// Layout: nodes (2..8), k (1..16), s, t (never s), two bytes whose common bits forbid nodes (t
// never), a flag byte (bit 0: weights (w << 28) + 2^i for arc i, so that no two paths cost the
// same; bit 1: an arc filter), then four bytes per arc (tail, head, weight 0..15, length 0..15
// whose top bit forbids the arc under the filter), at most 28 arcs.
inline SmallQuery decode_small_query(Bytes& in) {
  SmallQuery q;
  const std::uint32_t n = 2 + in.below(7);
  q.k = 1 + in.below(16);
  const std::uint32_t s = in.below(n);
  q.s = NodeId(s);
  q.t = NodeId((s + 1 + in.below(n - 1)) % n);
  const std::uint32_t forbidden = in.byte() & in.byte();
  q.node_ok.assign(n, true);
  for (std::uint32_t v = 0; v < n; ++v) q.node_ok[v] = (forbidden >> v & 1u) == 0;
  q.node_ok[q.t.index()] = true;
  const std::uint8_t flags = in.byte();
  q.distinct_costs = (flags & 1u) != 0;
  const bool filter = (flags & 2u) != 0;
  std::vector<ArcEnds> arcs;
  std::vector<std::int64_t> weights, lengths;
  while (!in.empty() && arcs.size() < 28) {
    const NodeId tail(in.below(n)), head(in.below(n));
    const std::int64_t w = in.below(16);
    const std::uint8_t length = in.byte();
    arcs.push_back({tail, head});
    weights.push_back(q.distinct_costs ? (w << 28) + (std::int64_t{1} << arcs.size()) : w);
    lengths.push_back(length & 15u);
    q.arc_ok.push_back(!filter || (length & 0x80u) == 0);
  }
  // The graph orders arcs by tail: weights, lengths and the filter follow its map.
  std::vector<ArcId> arc_of_input;
  q.wg.graph = StaticDigraph(n, arcs, &arc_of_input);
  q.wg.weight.assign(arcs.size(), 0);
  q.length.assign(arcs.size(), 0);
  std::vector<bool> arc_ok(arcs.size(), true);
  for (std::size_t i = 0; i < arcs.size(); ++i) {
    const ArcId a = arc_of_input[i];
    q.wg.weight[a] = weights[i];
    q.length[a] = lengths[i];
    arc_ok[a.index()] = q.arc_ok[i];
  }
  q.arc_ok = std::move(arc_ok);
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
    FUZZ_CHECK(q.arc_ok[p.arcs[j].index()]);
    FUZZ_CHECK(q.node_ok[p.nodes[j + 1].index()]);
    sum += q.wg.weight[p.arcs[j]];
  }
  FUZZ_CHECK(sum == p.cost);
}

}  // namespace dynroute::fuzz
