// k shortest simple paths against brute-force enumeration of every simple path, on many small
// random multigraphs (fixed seeds): ties, parallel arcs, zero weights, disconnected pairs, s == t,
// and k larger than the number of paths. Also the lazy generator against the batch call, and
// textbook Yen against both.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <set>

#include "dynroute/dynroute.hpp"
#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/ksp/mandatory.hpp"
#include "dynroute/ksp/yen.hpp"
#include "support/random_graphs.hpp"

namespace test_ksp {

using namespace dynroute;

namespace {

using dynroute::testing::all_simple_paths;

// The checks every returned list must pass.
template <class AF = AllowAll, class NF = AllowAll>
void check_paths(const WeightedGraph<std::int64_t>& wg, NodeId s, NodeId t,
                 const KShortestPaths<std::int64_t>& got, std::size_t k, const AF& arc_ok = {},
                 const NF& node_ok = {}) {
  auto oracle = all_simple_paths(wg, s, t, arc_ok, node_ok);
  std::vector<std::int64_t> want;
  for (const auto& [c, arcs] : oracle) want.push_back(c);
  std::sort(want.begin(), want.end());
  want.resize(std::min(want.size(), k));
  REQUIRE(got.paths.size() == got.costs.size());
  CHECK(got.costs == want);
  std::set<std::vector<ArcId>> distinct;
  for (std::size_t i = 0; i < got.paths.size(); ++i) {
    const auto& p = got.paths[i];
    CHECK(p.cost == got.costs[i]);
    if (i > 0) CHECK(got.costs[i - 1] <= got.costs[i]);
    REQUIRE(p.nodes.size() == p.arcs.size() + 1);
    CHECK(p.nodes.front() == s);
    CHECK(p.nodes.back() == t);
    std::int64_t sum = 0;
    std::set<NodeId> seen(p.nodes.begin(), p.nodes.end());
    CHECK(seen.size() == p.nodes.size());  // simple
    for (std::size_t j = 0; j < p.arcs.size(); ++j) {
      CHECK(wg.graph.tail(p.arcs[j]) == p.nodes[j]);
      CHECK(wg.graph.head(p.arcs[j]) == p.nodes[j + 1]);
      CHECK(arc_ok(p.arcs[j]));
      CHECK(node_ok(p.nodes[j + 1]));
      sum += wg.weight[p.arcs[j]];
    }
    CHECK(sum == p.cost);
    distinct.insert(p.arcs);
  }
  CHECK(distinct.size() == got.paths.size());
}

}  // namespace

TEST_CASE("k shortest simple paths equal brute-force enumeration on random multigraphs") {
  std::mt19937_64 rng(314159);
  std::size_t graphs = 0, queries = 0, paths = 0, short_lists = 0, long_lists = 0;
  for (int round = 0; round < 700; ++round) {
    const auto wg = dynroute::testing::random_graph(
        rng, {round % 2 == 0 ? 1u : 5u, 8, round % 2 == 0 ? 2.0 : 4.0, round % 3 == 0 ? 1u : 6u});
    ++graphs;
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    for (int q = 0; q < 6; ++q) {
      const NodeId s(pick(rng)), t(pick(rng));
      const std::size_t k = std::uniform_int_distribution<std::size_t>(1, 25)(rng);
      const auto got = k_shortest_paths(wg.graph, wg.weight, s, t, k);
      check_paths(wg, s, t, got, k);
      ++queries;
      paths += got.paths.size();
      if (got.paths.size() < k) ++short_lists;
      if (got.paths.size() >= 10) ++long_lists;
    }
  }
  MESSAGE(graphs << " graphs, " << queries << " queries, " << paths << " paths; " << short_lists
                 << " queries had fewer than k paths, " << long_lists << " had 10 or more");
  CHECK(short_lists > 100);  // k larger than the number of paths is well covered
  CHECK(long_lists > 300);   // and so are long lists
}

TEST_CASE("textbook Yen returns the same cost lists") {
  std::mt19937_64 rng(2718);
  for (int round = 0; round < 500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {1, 7, 2.2, 4});
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    const std::size_t k = std::uniform_int_distribution<std::size_t>(1, 20)(rng);
    const auto yen = yen_k_shortest_paths(wg.graph, wg.weight, s, t, k);
    CHECK_FALSE(yen.timed_out);
    check_paths(wg, s, t, yen, k);
    CHECK(yen.costs == k_shortest_paths(wg.graph, wg.weight, s, t, k).costs);
  }
}

TEST_CASE("the lazy generator yields exactly the batch result, path by path") {
  std::mt19937_64 rng(1618);
  for (int round = 0; round < 500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {2, 8, 2.0, 5});
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    const auto batch = k_shortest_paths(wg.graph, wg.weight, s, t, 30);
    KShortestPathsGenerator gen(wg.graph, wg.weight, s, t);
    for (const auto& p : batch.paths) {
      const auto q = gen.next();
      REQUIRE(q.has_value());
      CHECK(*q == p);
    }
    if (batch.paths.size() < 30) CHECK_FALSE(gen.next().has_value());
  }
}

TEST_CASE("forbidden arcs and nodes are honoured") {
  std::mt19937_64 rng(42);
  for (int round = 0; round < 600; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {2, 7, 2.5, 5});
    std::bernoulli_distribution drop_arc(0.2), drop_node(0.15);
    std::vector<bool> arc_allowed, node_allowed;
    for (std::size_t a = 0; a < wg.graph.num_arcs(); ++a) arc_allowed.push_back(!drop_arc(rng));
    for (std::size_t v = 0; v < wg.graph.num_nodes(); ++v) node_allowed.push_back(!drop_node(rng));
    auto arc_ok = [&](ArcId a) { return static_cast<bool>(arc_allowed[a.index()]); };
    auto node_ok = [&](NodeId v) { return static_cast<bool>(node_allowed[v.index()]); };
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    const auto got = k_shortest_paths(wg.graph, wg.weight, s, t, 15, arc_ok, node_ok);
    check_paths(wg, s, t, got, 15, arc_ok, node_ok);
  }
}

TEST_CASE("filters that cut the unfiltered shortest path: integer and float weights") {
  // The first search and the tree must apply the same filters (the source exempt from the node
  // filter), or the tree's potential would not fit the filtered graph. Each round forbids an
  // interior node or an arc of the unfiltered shortest path, and the source every third round.
  std::mt19937_64 rng(4242);
  std::size_t detours = 0;
  for (int round = 0; round < 900; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {3, 8, 3.0, 6});
    const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    const auto best = shortest_path(wg.graph, wg.weight, s, t);
    if (!best || best->arcs.empty()) continue;
    std::vector<bool> arc_allowed(wg.graph.num_arcs(), true),
        node_allowed(wg.graph.num_nodes(), true);
    std::uniform_int_distribution<std::size_t> on_path(0, best->arcs.size() - 1);
    const std::size_t cut = on_path(rng);
    if (round % 2 == 0 && cut > 0) {
      node_allowed[best->nodes[cut].index()] = false;
    } else {
      arc_allowed[best->arcs[cut].index()] = false;
    }
    if (round % 3 == 0) node_allowed[s.index()] = false;
    auto arc_ok = [&](ArcId a) { return static_cast<bool>(arc_allowed[a.index()]); };
    auto node_ok = [&](NodeId v) { return static_cast<bool>(node_allowed[v.index()]); };
    const auto got = k_shortest_paths(wg.graph, wg.weight, s, t, 12, arc_ok, node_ok);
    check_paths(wg, s, t, got, 12, arc_ok, node_ok);
    ArcArray<double> w(wg.graph.num_arcs());
    for (std::uint32_t a = 0; a < wg.graph.num_arcs(); ++a) {
      w[ArcId(a)] = 0.1 * static_cast<double>(wg.weight[ArcId(a)]);
    }
    const auto real = k_shortest_paths(wg.graph, w, s, t, 12, arc_ok, node_ok);
    REQUIRE(real.costs.size() == got.costs.size());
    for (std::size_t i = 0; i < got.costs.size(); ++i) {
      CHECK(real.costs[i] == doctest::Approx(0.1 * static_cast<double>(got.costs[i])));
    }
    detours += !got.costs.empty() && got.costs[0] > best->cost;
  }
  CHECK(detours > 100);  // the cut forced a longer first path in many rounds
}

TEST_CASE("weights near the integer limit: no overflow in bounds or growth") {
  // Path costs just below INT64_MAX (the "unreached" marker is the maximum): the growth limit
  // and the bound of a head that cannot reach t must not wrap (UBSan checks in CI).
  std::mt19937_64 rng(77);
  for (int round = 0; round < 300; ++round) {
    const auto small = dynroute::testing::random_graph(rng, {3, 7, 2.5, 3});
    WeightedGraph<std::int64_t> wg = small;
    for (auto& x : wg.weight) x = x * 250'000'000'000'000'000LL + 1;  // 2.5e17 per unit
    const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    const auto got = k_shortest_paths(wg.graph, wg.weight, s, t, 8);
    check_paths(wg, s, t, got, 8);
  }
}

TEST_CASE("an enumeration runs to the end: every simple path of a 5 x 5 grid, then none") {
  const auto grid = io::make_grid(5, 5);
  WeightedGraph<std::int64_t> wg{grid.graph, ArcArray<std::int64_t>(grid.graph.num_arcs())};
  for (std::uint32_t a = 0; a < grid.graph.num_arcs(); ++a)
    wg.weight[ArcId(a)] = grid.weight[ArcId(a)];
  const std::size_t all =
      dynroute::testing::all_simple_paths(wg, NodeId(0), NodeId(24), AllowAll{}, AllowAll{}).size();
  KShortestPathsQuery<StaticDigraph, std::int64_t> query(wg.graph);
  auto paths = query.enumerate(wg.weight, NodeId(0), NodeId(24));
  std::size_t count = 0;
  std::int64_t last = 0;
  while (const auto p = paths.next()) {
    CHECK(p->cost >= last);
    last = p->cost;
    ++count;
  }
  CHECK(count == all);
  CHECK(all > 8000);
  CHECK_FALSE(paths.next().has_value());
}

TEST_CASE("output is deterministic and ties follow the documented order") {
  // Four equal-cost routes through a diamond chain: the first is the tree path, then ready paths
  // in lexicographic node order.
  std::vector<ArcEnds> arcs = {{NodeId(0), NodeId(1)}, {NodeId(0), NodeId(2)},
                               {NodeId(1), NodeId(3)}, {NodeId(2), NodeId(3)},
                               {NodeId(3), NodeId(4)}, {NodeId(3), NodeId(5)},
                               {NodeId(4), NodeId(6)}, {NodeId(5), NodeId(6)}};
  std::vector<std::int64_t> w(arcs.size(), 1);
  const auto wg = make_weighted_graph<std::int64_t>(7, arcs, w);
  const auto a = k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(6), 10);
  const auto b = k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(6), 10);
  REQUIRE(a.paths.size() == 4);
  CHECK(a.costs == std::vector<std::int64_t>{4, 4, 4, 4});
  for (std::size_t i = 0; i < 4; ++i) CHECK(a.paths[i] == b.paths[i]);
  // Paths 2..4 were all ready when path 2 was chosen, or derived later: never out of order.
  CHECK(a.paths[1].nodes < a.paths[2].nodes);
}

TEST_CASE("bad input to k-shortest paths throws, naming the value") {
  const auto wg = io::make_grid(3, 3);
  CHECK_THROWS_WITH_AS(k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(8), 0),
                       "k_shortest_paths: k is 0; ask for at least one path", InvalidArgument);
  CHECK_THROWS_WITH_AS(k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(9), 3),
                       "target node 9 is out of range: the graph has 9 nodes", InvalidArgument);
  ArcArray<double> w(wg.graph.num_arcs(), 1.0);
  w[ArcId(5)] = -1.0;
  CHECK_THROWS_AS(k_shortest_paths(wg.graph, w, NodeId(0), NodeId(8), 3), InvalidArgument);
}

TEST_CASE("grid 300x300 k = 10 gives the issue's cost list") {
  const auto wg = io::make_grid(300, 300);
  const auto r = k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(89999), 10);
  CHECK(r.costs == std::vector<std::int64_t>{142825, 142825, 142830, 142830, 142833, 142833, 142833,
                                             142833, 142834, 142834});
}

TEST_CASE("grid 100x100 agrees with textbook Yen for k = 12") {
  const auto wg = io::make_grid(100, 100);
  const auto fast = k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(9999), 12);
  const auto yen = yen_k_shortest_paths(wg.graph, wg.weight, NodeId(0), NodeId(9999), 12);
  CHECK(fast.costs == yen.costs);
  CHECK(fast.costs.front() == 45952);
}

TEST_CASE("floating-point weights with ties: cost lists equal brute-force enumeration") {
  // Weights in steps of 0.1: equal-cost paths whose sums round differently, the case where a
  // guided reverse tree's keys and the bounds of lazily resolved sidetracks meet rounding.
  std::mt19937_64 rng(1618);
  std::size_t long_lists = 0;
  for (int round = 0; round < 600; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {3, 8, 3.0, 3});
    ArcArray<double> w(wg.graph.num_arcs());
    for (std::uint32_t a = 0; a < wg.graph.num_arcs(); ++a) {
      w[ArcId(a)] = 0.1 * static_cast<double>(wg.weight[ArcId(a)]);
    }
    const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    std::vector<double> want;
    for (const auto& [c, arcs] :
         dynroute::testing::all_simple_paths(wg, s, t, AllowAll{}, AllowAll{})) {
      double sum = 0;
      for (ArcId a : arcs) sum += w[a];
      want.push_back(sum);
    }
    std::sort(want.begin(), want.end());
    const std::size_t k = 12;
    want.resize(std::min(want.size(), k));
    const auto got = k_shortest_paths(wg.graph, w, s, t, k);
    REQUIRE(got.costs.size() == want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      CHECK(got.costs[i] == doctest::Approx(want[i]).epsilon(1e-9));
      const auto& nodes = got.paths[i].nodes;
      CHECK(std::set<NodeId>(nodes.begin(), nodes.end()).size() == nodes.size());
    }
    long_lists += want.size() >= 10;
  }
  CHECK(long_lists > 50);
}

TEST_CASE("the reverse tree stays on the corridor: a grid query settles few of its nodes") {
  // Work counters, not time: the forward search settles the grid (corner to corner), the tree
  // guided by it only the nodes near the k cheapest paths.
  const auto wg = io::make_grid(100, 100);
  KShortestPathsQuery<StaticDigraph, std::int64_t> query(wg.graph);
  const auto r = query.run(wg.weight, NodeId(0), NodeId(9999), 10);
  REQUIRE(r.size() == 10);
  const auto& stats = query.stats();
  MESSAGE("forward " << stats.forward_nodes << ", tree " << stats.tree_nodes << ", searches "
                     << stats.resolved_by_search << " touching " << stats.search_nodes);
  CHECK(stats.forward_nodes > 9000);
  CHECK(stats.tree_nodes < 1000);
  // A query with a forbidden target searches nothing, and says so (not the last query's work).
  auto not_t = [](NodeId v) { return v != NodeId(9999); };
  CHECK(query.run(wg.weight, NodeId(0), NodeId(9999), 10, AllowAll{}, not_t).size() == 0);
  CHECK(query.stats().forward_nodes == 0);
  CHECK(query.stats().tree_nodes == 0);
}

TEST_CASE("mandatory arcs: exactly the simple paths using them in order, against enumeration") {
  std::mt19937_64 rng(777);
  std::size_t nonempty = 0;
  for (int round = 0; round < 500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {3, 8, 3.0, 6});
    if (wg.graph.num_arcs() == 0) continue;
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    std::uniform_int_distribution<std::uint32_t> pick_arc(
        0, static_cast<std::uint32_t>(wg.graph.num_arcs() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    // Half the time the arcs come from some simple s-t path (so a path exists), else at random.
    const auto every = all_simple_paths(wg, s, t, AllowAll{}, AllowAll{});
    std::vector<ArcId> mandatory{ArcId(pick_arc(rng))};
    if (round % 2 == 0) mandatory.push_back(ArcId(pick_arc(rng)));
    if (round % 4 < 2 && !every.empty()) {
      const auto& arcs = every[rng() % every.size()].second;
      if (arcs.size() >= 2) mandatory = {arcs[arcs.size() / 3], arcs[(2 * arcs.size()) / 3]};
    }
    const std::size_t k = 8;
    const auto got = k_shortest_paths_through(wg.graph, wg.weight, s, mandatory, t, k);
    CHECK_FALSE(got.budget_exhausted);
    std::vector<std::int64_t> want;
    for (const auto& [cost, arcs] : every) {
      std::size_t next = 0;  // mandatory arcs matched so far, in order
      for (ArcId a : arcs) {
        if (next < mandatory.size() && a == mandatory[next]) ++next;
      }
      if (next == mandatory.size()) want.push_back(cost);
    }
    std::sort(want.begin(), want.end());
    want.resize(std::min(want.size(), k));
    CHECK(got.costs == want);
    for (const auto& p : got.paths) {
      std::set<NodeId> distinct(p.nodes.begin(), p.nodes.end());
      CHECK(distinct.size() == p.nodes.size());
      std::size_t next = 0;
      for (ArcId a : p.arcs) {
        if (next < mandatory.size() && a == mandatory[next]) ++next;
      }
      CHECK(next == mandatory.size());
    }
    nonempty += got.paths.empty() ? 0 : 1;
  }
  MESSAGE(nonempty << " of 500 queries had a path through the mandatory arcs");
  CHECK(nonempty > 100);
}

TEST_CASE("alternatives: exact_filter equals the definition on random graphs without ties") {
  std::mt19937_64 rng(4242);
  for (int round = 0; round < 400; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {4, 8, 3.0, 1000000});
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    if (s == t) continue;
    AlternativesOptions o;
    o.method = AlternativesMethod::exact_filter;
    o.k = 3;
    o.theta = 0.4;
    o.max_stretch = 1e18;  // the definition has no stretch bound
    const auto got = alternatives(wg.graph, wg.weight, s, t, o);
    // The definition: walk all simple paths by cost, keep each dissimilar enough to those kept.
    auto all = all_simple_paths(wg, s, t, AllowAll{}, AllowAll{});
    std::sort(all.begin(), all.end());
    std::vector<Path<std::int64_t>> kept;
    for (const auto& [cost, arcs] : all) {
      if (kept.size() == o.k) break;
      Path<std::int64_t> p{{}, arcs, cost};
      bool ok = true;
      for (const auto& q : kept) ok = ok && path_similarity(p, q, wg.weight) <= o.theta;
      if (ok) kept.push_back(p);
    }
    REQUIRE(got.paths.size() == kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) CHECK(got.costs[i] == kept[i].cost);
  }
}

TEST_CASE("alternatives: every method returns valid, dissimilar paths with stretch") {
  std::mt19937_64 rng(99);
  for (auto method :
       {AlternativesMethod::exact_filter, AlternativesMethod::esx, AlternativesMethod::penalty}) {
    CAPTURE(to_string(method));
    std::size_t found_three = 0;
    for (int round = 0; round < 40; ++round) {
      const auto wg = io::make_grid(12, 12);
      std::uniform_int_distribution<std::uint32_t> pick(0, 143);
      const NodeId s(pick(rng)), t(pick(rng));
      if (s == t) continue;
      AlternativesOptions o;
      o.method = method;
      o.k = 3;
      o.theta = 0.5;
      o.max_examined = 20000;
      const auto got = alternatives(wg.graph, wg.weight, s, t, o);
      REQUIRE_FALSE(got.paths.empty());
      const auto best = shortest_path(wg.graph, wg.weight, s, t);
      CHECK(got.costs[0] == best->cost);
      REQUIRE(got.similarity.size() == got.paths.size());
      for (std::size_t i = 0; i < got.paths.size(); ++i) {
        const auto& p = got.paths[i];
        std::int64_t sum = 0;
        for (std::size_t j = 0; j < p.arcs.size(); ++j) {
          CHECK(wg.graph.tail(p.arcs[j]) == p.nodes[j]);
          sum += wg.weight[p.arcs[j]];
        }
        CHECK(sum == got.costs[i]);
        CHECK(got.stretch[i] == doctest::Approx(static_cast<double>(got.costs[i]) /
                                                static_cast<double>(got.costs[0])));
        CHECK(got.stretch[i] >= 1.0);
        for (std::size_t j = 0; j < got.paths.size(); ++j) {
          if (i != j) CHECK(got.similarity[i][j] <= 0.5);
          CHECK(got.similarity[i][j] ==
                doctest::Approx(path_similarity(p, got.paths[j], wg.weight)));
        }
      }
      found_three += got.paths.size() == 3 ? 1 : 0;
    }
    CHECK(found_three >= 20);
  }
}

TEST_CASE("ESX puts back a batch that would cut s from t and excludes the next arcs instead") {
  // 0 -> {1, 2} -> 3 -> 4 -> {5, 6} -> 7: every way passes the bridge 3 -> 4, the longest arc,
  // which ESX's first batch would exclude. Weights (= lengths) 3, the bridge 10, the arcs 0 -> 2
  // and 4 -> 6 4.
  const std::vector<ArcEnds> arcs = {
      {NodeId(0), NodeId(1)}, {NodeId(0), NodeId(2)}, {NodeId(1), NodeId(3)},
      {NodeId(2), NodeId(3)}, {NodeId(3), NodeId(4)}, {NodeId(4), NodeId(5)},
      {NodeId(4), NodeId(6)}, {NodeId(5), NodeId(7)}, {NodeId(6), NodeId(7)}};
  const std::vector<std::int64_t> w = {3, 4, 3, 3, 10, 3, 4, 3, 3};
  const auto wg = make_weighted_graph<std::int64_t>(8, arcs, w);
  AlternativesOptions o;
  o.method = AlternativesMethod::esx;
  o.k = 3;
  o.theta = 0.8;
  const auto got = alternatives(wg.graph, wg.weight, NodeId(0), NodeId(7), o);
  // The shortest (22, by 1 and 5); then, the bridge put back, one by 2 (23: it shares 16 of 22).
  REQUIRE(got.paths.size() >= 2);
  CHECK(got.costs[0] == 22);
  CHECK(got.paths[0].nodes ==
        std::vector<NodeId>{NodeId(0), NodeId(1), NodeId(3), NodeId(4), NodeId(5), NodeId(7)});
  CHECK(got.costs[1] == 23);
  CHECK(got.paths[1].nodes[1] == NodeId(2));
}

TEST_CASE("alternatives report their work: the nodes their searches touched") {
  // At least every node of the paths returned (each was settled or labelled by some search), at
  // most every node once per search plus the tree.
  const auto wg = io::make_grid(12, 12);
  AlternativesQuery<StaticDigraph, std::int64_t> query(wg.graph);
  for (auto method :
       {AlternativesMethod::exact_filter, AlternativesMethod::esx, AlternativesMethod::penalty}) {
    CAPTURE(to_string(method));
    const AlternativesOptions o{.method = method, .k = 3, .max_examined = 20000};
    const auto got = query.run(wg.weight, wg.weight, NodeId(0), NodeId(143), o);
    REQUIRE(got.size() >= 2);
    std::set<NodeId> on_paths;
    for (std::size_t i = 0; i < got.size(); ++i) {
      on_paths.insert(got[i].nodes.begin(), got[i].nodes.end());
    }
    CHECK(got.nodes_touched() >= on_paths.size());
    CHECK(got.nodes_touched() <= (got.searches() + 3) * wg.graph.num_nodes());
  }
}

TEST_CASE("alternatives expose their reverse tree: exact where settled, radius below the rest") {
  std::mt19937_64 rng(1221);
  std::size_t settled = 0, unsettled = 0;
  for (int round = 0; round < 400; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const auto d = dynroute::testing::floyd_warshall(g, wg.weight, AllowAll{}, AllowAll{});
    AlternativesQuery<StaticDigraph, std::int64_t> query(g);
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(g.num_nodes() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    for (auto method : {AlternativesMethod::esx, AlternativesMethod::penalty}) {
      const AlternativesOptions o{.method = method, .k = 3};
      (void)query.run(wg.weight, wg.weight, s, t, o);
      const auto* tree = query.reverse_tree();
      REQUIRE(tree != nullptr);
      CHECK(tree->target() == t);
      for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
        if (tree->settled(NodeId(v))) {
          ++settled;
          CHECK(tree->distance_to_target(NodeId(v)) == d[v][t.index()]);
        } else {
          ++unsettled;
          CHECK(tree->radius() <= d[v][t.index()]);
        }
      }
    }
    // No tree of this query after the exact method.
    (void)query.run(wg.weight, wg.weight, s, t,
                    {.method = AlternativesMethod::exact_filter, .k = 2});
    CHECK(query.reverse_tree() == nullptr);
  }
  CHECK(settled > 1000);
  CHECK(unsettled > 100);
}

TEST_CASE("alternatives: bad options throw, naming the value") {
  const auto wg = io::make_grid(3, 3);
  AlternativesOptions o;
  o.theta = 1.5;
  CHECK_THROWS_WITH_AS(alternatives(wg.graph, wg.weight, NodeId(0), NodeId(8), o),
                       "alternatives: theta 1.500000 is outside [0, 1]", InvalidArgument);
  o.theta = 0.5;
  o.k = 0;
  CHECK_THROWS_WITH_AS(alternatives(wg.graph, wg.weight, NodeId(0), NodeId(8), o),
                       "alternatives: k is 0; ask for at least one path", InvalidArgument);
  CHECK_THROWS_WITH_AS(
      parse_alternatives_method("fastest"),
      "unknown alternatives method 'fastest'; expected exact_filter, esx or penalty",
      InvalidArgument);
  CHECK_THROWS_WITH_AS(
      k_shortest_paths_through(wg.graph, wg.weight, NodeId(0), {ArcId(99)}, NodeId(8), 2),
      "mandatory arc #0 (99) is out of range: the graph has 24 arcs", InvalidArgument);
}

}  // namespace test_ksp
