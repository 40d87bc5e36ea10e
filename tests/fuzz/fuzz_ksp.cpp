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

namespace {

using Query = KShortestPathsQuery<StaticDigraph, std::int64_t>;

// The batch result of a query, owned (views die with the next query).
template <class AF, class NF>
KShortestPaths<std::int64_t> batch(Query& query, const fuzz::SmallQuery& q, NodeId s, NodeId t,
                                   const AF& arc_ok, const NF& node_ok) {
  return query.run(q.wg.weight, s, t, q.k, arc_ok, node_ok).to_owned();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const fuzz::SmallQuery q = fuzz::decode_small_query(in);
  const auto node_ok = [&](NodeId v) { return static_cast<bool>(q.node_ok[v.index()]); };
  const auto arc_ok = [&](ArcId a) { return static_cast<bool>(q.arc_ok[a.index()]); };
  const auto& g = q.wg.graph;

  std::vector<std::int64_t> want;
  for (const auto& [cost, arcs] : testing::all_simple_paths(q.wg, q.s, q.t, arc_ok, node_ok)) {
    want.push_back(cost);
  }
  std::sort(want.begin(), want.end());
  want.resize(std::min(want.size(), q.k));

  Query batch_query(g);
  const auto got = batch_query.run(q.wg.weight, q.s, q.t, q.k, arc_ok, node_ok);
  FUZZ_CHECK(got.size() == want.size());
  std::set<std::vector<ArcId>> distinct;
  for (std::size_t i = 0; i < got.size(); ++i) {
    fuzz::check_path(q, got[i]);
    FUZZ_CHECK(got[i].cost == want[i]);
    FUZZ_CHECK(got.cost(i) == got[i].cost);
    FUZZ_CHECK(distinct.insert({got[i].arcs.begin(), got[i].arcs.end()}).second);
  }
  const KShortestPaths<std::int64_t> first = got.to_owned();

  Dijkstra<StaticDigraph, std::int64_t> dijkstra(g);
  const bool reachable = dijkstra.run(q.wg.weight, q.s, q.t, arc_ok, node_ok);
  FUZZ_CHECK(reachable == !first.paths.empty());
  if (reachable) FUZZ_CHECK(dijkstra.target_cost() == first.costs[0]);

  Query lazy_query(g);
  auto lazy = lazy_query.enumerate(q.wg.weight, q.s, q.t, arc_ok, node_ok);
  for (std::size_t i = 0; i < first.paths.size(); ++i) {
    const auto p = lazy.next();
    FUZZ_CHECK(p.has_value());
    FUZZ_CHECK(p->cost == first.costs[i]);
    // k == 1 is one forward Dijkstra: among equal-cost shortest paths it may pick another one
    // than the enumeration's first (the contract says so). Otherwise the paths are the same.
    if (q.k == 1) continue;
    FUZZ_CHECK(std::equal(p->arcs.begin(), p->arcs.end(), first.paths[i].arcs.begin(),
                          first.paths[i].arcs.end()));
  }
  if (first.paths.size() < q.k) FUZZ_CHECK(!lazy.next().has_value());

  // The query object reused: the reverse query, then the first one again, must give what fresh
  // objects give (a reset that leaves marks, labels or pooled paths behind shows here).
  Query fresh(g);
  FUZZ_CHECK(batch(batch_query, q, q.t, q.s, arc_ok, node_ok) ==
             batch(fresh, q, q.t, q.s, arc_ok, node_ok));
  FUZZ_CHECK(batch(batch_query, q, q.s, q.t, arc_ok, node_ok) == first);
  return 0;
}
