// Invariants of the exact k shortest simple paths on small graphs decoded from the bytes, against
// depth-first enumeration of every simple path: each path valid and simple, its cost the sum of
// its weights, costs non-decreasing and equal to the k smallest of the enumeration (so the count is
// min(k, all simple paths) and the first is a Dijkstra shortest path), no path twice, and the lazy
// enumeration yields exactly the batch result (for k = 1 the same cost: see the contract).
#include <algorithm>
#include <cstdint>
#include <set>
#include <vector>

#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "fuzz/fuzz_support.hpp"
#include "fuzz/small_graph.hpp"
#include "support/random_graphs.hpp"

using namespace dynroute;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const fuzz::SmallQuery q = fuzz::decode_small_query(in);
  const auto node_ok = [&](NodeId v) { return static_cast<bool>(q.node_ok[v.index()]); };
  const auto& g = q.wg.graph;

  std::vector<std::int64_t> want;
  for (const auto& [cost, arcs] : testing::all_simple_paths(q.wg, q.s, q.t, AllowAll{}, node_ok)) {
    want.push_back(cost);
  }
  std::sort(want.begin(), want.end());
  want.resize(std::min(want.size(), q.k));

  KShortestPathsQuery<StaticDigraph, std::int64_t> batch_query(g);
  const auto got = batch_query.run(q.wg.weight, q.s, q.t, q.k, AllowAll{}, node_ok);
  FUZZ_CHECK(got.size() == want.size());
  std::set<std::vector<ArcId>> distinct;
  for (std::size_t i = 0; i < got.size(); ++i) {
    fuzz::check_path(q, got[i]);
    FUZZ_CHECK(got[i].cost == want[i]);
    FUZZ_CHECK(got.cost(i) == got[i].cost);
    FUZZ_CHECK(distinct.insert({got[i].arcs.begin(), got[i].arcs.end()}).second);
  }

  Dijkstra<StaticDigraph, std::int64_t> dijkstra(g);
  const bool reachable = dijkstra.run(q.wg.weight, q.s, q.t, AllowAll{}, node_ok);
  FUZZ_CHECK(reachable == !got.empty());
  if (reachable) FUZZ_CHECK(dijkstra.target_cost() == got[0].cost);

  KShortestPathsQuery<StaticDigraph, std::int64_t> lazy_query(g);
  auto lazy = lazy_query.enumerate(q.wg.weight, q.s, q.t, AllowAll{}, node_ok);
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto p = lazy.next();
    FUZZ_CHECK(p.has_value());
    FUZZ_CHECK(p->cost == got[i].cost);
    // k == 1 is one forward Dijkstra: among equal-cost shortest paths it may pick another one
    // than the enumeration's first (the contract says so). Otherwise the paths are the same.
    if (q.k == 1) continue;
    FUZZ_CHECK(std::equal(p->arcs.begin(), p->arcs.end(), got[i].arcs.begin(), got[i].arcs.end()));
    FUZZ_CHECK(
        std::equal(p->nodes.begin(), p->nodes.end(), got[i].nodes.begin(), got[i].nodes.end()));
  }
  if (got.size() < q.k) FUZZ_CHECK(!lazy.next().has_value());
  return 0;
}
