// The query objects of search/ and ksp/ as a navigator uses them: reused for many queries (each
// result equal to a fresh one's), edge-to-segment queries (several sources with start offsets,
// several targets with end offsets) against brute-force enumeration on random graphs, and paths
// through mandatory nodes against enumeration.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "dynroute/dynroute.hpp"
#include "support/random_graphs.hpp"

namespace test_queries {

using namespace dynroute;
using dynroute::testing::all_segment_paths;
using dynroute::testing::all_simple_paths;
using dynroute::testing::random_graph;
using Ends = std::vector<Endpoint<std::int64_t>>;

namespace {

// Up to `count` distinct random nodes with offsets in [0, max_offset].
Ends random_ends(std::mt19937_64& rng, std::size_t num_nodes, std::size_t count,
                 std::int64_t max_offset) {
  std::vector<std::uint32_t> nodes(num_nodes);
  for (std::uint32_t v = 0; v < num_nodes; ++v) nodes[v] = v;
  std::shuffle(nodes.begin(), nodes.end(), rng);
  Ends out;
  std::uniform_int_distribution<std::int64_t> offset(0, max_offset);
  for (std::size_t i = 0; i < std::min(count, num_nodes); ++i) {
    out.push_back({NodeId(nodes[i]), offset(rng)});
  }
  return out;
}

// A returned segment path must chain from one of the sources to one of the targets in g, avoid
// what the filters forbid (sources exempt), and cost start offset + arcs + end offset.
template <class Weight, class AF, class NF>
void check_segment_path(const WeightedGraph<Weight>& wg, const PathView<std::int64_t>& p,
                        const Ends& sources, const Ends& targets, const AF& arc_ok,
                        const NF& node_ok) {
  REQUIRE(p.nodes.size() == p.arcs.size() + 1);
  auto offset_of = [](const Ends& ends, NodeId v) {
    for (const auto& e : ends)
      if (e.node == v) return e.offset;
    return std::int64_t{-1};
  };
  const std::int64_t start = offset_of(sources, p.nodes.front());
  const std::int64_t end = offset_of(targets, p.nodes.back());
  REQUIRE(start >= 0);
  REQUIRE(end >= 0);
  std::int64_t sum = start + end;
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    CHECK(wg.graph.tail(p.arcs[i]) == p.nodes[i]);
    CHECK(wg.graph.head(p.arcs[i]) == p.nodes[i + 1]);
    CHECK(arc_ok(p.arcs[i]));
    CHECK((node_ok(p.nodes[i + 1]) || offset_of(sources, p.nodes[i + 1]) >= 0));
    sum += wg.weight[p.arcs[i]];
  }
  CHECK(sum == p.cost);
  CHECK(std::set<NodeId>(p.nodes.begin(), p.nodes.end()).size() == p.nodes.size());
}

struct Filters {
  std::vector<bool> arc, node;
  static Filters random(std::mt19937_64& rng, const StaticDigraph& g, double drop) {
    std::bernoulli_distribution d(drop);
    Filters f;
    for (std::size_t a = 0; a < g.num_arcs(); ++a) f.arc.push_back(!d(rng));
    for (std::size_t v = 0; v < g.num_nodes(); ++v) f.node.push_back(!d(rng));
    return f;
  }
};

// The similarity of the definition, written out: shared length over the shorter length; paths
// of length 0 are similar only to themselves (same ends, same arcs).
template <class L>
double similarity(const std::vector<ArcId>& p, NodeId p_source, NodeId p_target,
                  const std::vector<ArcId>& q, NodeId q_source, NodeId q_target, const L& len) {
  double shared = 0, lp = 0, lq = 0;
  for (ArcId a : p) lp += static_cast<double>(len(a));
  for (ArcId a : q) lq += static_cast<double>(len(a));
  for (ArcId a : p)
    if (std::find(q.begin(), q.end(), a) != q.end()) shared += static_cast<double>(len(a));
  const bool same = p == q && p_source == q_source && p_target == q_target;
  const double shorter = std::min(lp, lq);
  return shorter <= 0 ? (same ? 1.0 : 0.0) : shared / shorter;
}

std::vector<ArcId> arcs_of(const PathView<std::int64_t>& p) {
  return {p.arcs.begin(), p.arcs.end()};
}

}  // namespace

TEST_CASE("edge-to-segment Dijkstra and reverse tree equal enumeration with offsets") {
  std::mt19937_64 rng(4040);
  std::size_t reachable = 0, via_other_endpoint = 0;
  for (int round = 0; round < 1500; ++round) {
    const auto wg = random_graph(rng, {2, 8, 2.5, 9});
    const Filters f = Filters::random(rng, wg.graph, round % 3 == 0 ? 0.15 : 0.0);
    auto arc_ok = [&](ArcId a) { return f.arc[a.index()]; };
    auto node_ok = [&](NodeId v) { return f.node[v.index()]; };
    const Ends sources = random_ends(rng, wg.graph.num_nodes(), 1 + rng() % 3, 30);
    const Ends targets = random_ends(rng, wg.graph.num_nodes(), 1 + rng() % 3, 30);
    const auto all = all_segment_paths(wg, sources, targets, arc_ok, node_ok);
    Dijkstra<StaticDigraph, std::int64_t> search(wg.graph);
    const bool found = search.run(wg.weight, sources, targets, arc_ok, node_ok);
    REQUIRE(found == !all.empty());
    if (!found) continue;
    ++reachable;
    CHECK(search.target_cost() == all.front().cost);
    const auto p = search.path();
    check_segment_path(wg, {p.nodes, p.arcs, p.cost}, sources, targets, arc_ok, node_ok);
    // The reverse tree from the targets: the distance of each source plus its offset.
    ReverseShortestPathTree<StaticDigraph, std::int64_t> tree(wg.graph);
    tree.start(wg.weight, std::span<const Endpoint<std::int64_t>>(targets), arc_ok, node_ok);
    tree.settle(wg.weight, NodeId::invalid(), arc_ok, node_ok);
    for (const auto& src : sources) {
      std::int64_t best = dynroute::testing::unreachable;
      for (const auto& sp : all)
        if (sp.source == src.node) best = std::min(best, sp.cost - src.offset);
      // The tree's node filter does not exempt the sources (it has no sources), so compare only
      // where no forbidden source lies inside the paths: without node filters.
      if (round % 3 != 0) CHECK(tree.distance_to_target(src.node) == best);
    }
    for (std::size_t i = 0; i + 1 < all.size(); ++i) {
      for (const auto& e : targets) {
        if (e.node != all[i].target &&
            std::any_of(all[i].arcs.begin(), all[i].arcs.end(),
                        [&](ArcId a) { return wg.graph.head(a) == e.node; })) {
          ++via_other_endpoint;
        }
      }
    }
  }
  MESSAGE(reachable << " reachable segment queries; " << via_other_endpoint
                    << " enumerated paths pass another target");
  CHECK(reachable > 800);
  CHECK(via_other_endpoint > 100);
}

TEST_CASE("edge-to-segment k shortest paths equal enumeration with offsets") {
  std::mt19937_64 rng(5151);
  std::size_t long_lists = 0;
  for (int round = 0; round < 800; ++round) {
    const auto wg = random_graph(rng, {2, 7, 2.5, 9});
    const Filters f = Filters::random(rng, wg.graph, round % 4 == 0 ? 0.15 : 0.0);
    auto arc_ok = [&](ArcId a) { return f.arc[a.index()]; };
    auto node_ok = [&](NodeId v) { return f.node[v.index()]; };
    const Ends sources = random_ends(rng, wg.graph.num_nodes(), 1 + rng() % 3, 20);
    const Ends targets = random_ends(rng, wg.graph.num_nodes(), 1 + rng() % 3, 20);
    const std::size_t k = 1 + rng() % 15;
    const auto all = all_segment_paths(wg, sources, targets, arc_ok, node_ok);
    KShortestPathsQuery<StaticDigraph, std::int64_t> q(wg.graph);
    const auto got = q.run(wg.weight, sources, targets, k, arc_ok, node_ok);
    REQUIRE(got.size() == std::min(k, all.size()));
    std::set<std::vector<ArcId>> distinct;
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].cost == all[i].cost);
      check_segment_path(wg, got[i], sources, targets, arc_ok, node_ok);
      distinct.insert({got[i].arcs.begin(), got[i].arcs.end()});
    }
    // Distinct as (source, arcs, target): a one-node path is told apart by its node.
    std::set<std::vector<std::uint32_t>> keys;
    for (std::size_t i = 0; i < got.size(); ++i) {
      std::vector<std::uint32_t> key{got[i].nodes.front().value()};
      for (ArcId a : got[i].arcs) key.push_back(a.value());
      key.push_back(got[i].nodes.back().value());
      keys.insert(key);
    }
    CHECK(keys.size() == got.size());
    // The lazy enumeration yields the same costs, one by one.
    auto lazy = q.enumerate(wg.weight, sources, targets, arc_ok, node_ok);
    for (std::size_t i = 0; i < std::min<std::size_t>(all.size(), 20); ++i) {
      const auto p = lazy.next();
      REQUIRE(p.has_value());
      CHECK(p->cost == all[i].cost);
    }
    if (all.size() <= 20) CHECK_FALSE(lazy.next().has_value());
    long_lists += got.size() >= 5 ? 1 : 0;
    // The same object with other endpoints (other counts), then these again: a fresh answer.
    const Ends other = random_ends(rng, wg.graph.num_nodes(), 1 + rng() % 3, 20);
    q.run(wg.weight, other, sources, k, arc_ok, node_ok);
    const auto again = q.run(wg.weight, sources, targets, k, arc_ok, node_ok);
    REQUIRE(again.size() == std::min(k, all.size()));
    for (std::size_t i = 0; i < again.size(); ++i) CHECK(again[i].cost == all[i].cost);
  }
  CHECK(long_lists > 200);
}

TEST_CASE("a vehicle 40 m into its edge, target any of two edges: against enumeration") {
  // Random graphs stand for turn graphs: node = edge with a length, arc weight = time onto the
  // head edge (10 m/s). The vehicle is 40 m into edge `at`: its start offset is the rest of that
  // edge; the segment is two edges, reached when entered and driven (end offset 0).
  std::mt19937_64 rng(4040404);
  std::size_t checked = 0;
  for (int round = 0; round < 600; ++round) {
    const auto wg = random_graph(rng, {3, 9, 2.5, 60});
    const std::size_t n = wg.graph.num_nodes();
    std::uniform_int_distribution<std::int64_t> length(50, 400);
    std::vector<std::int64_t> edge_length(n);
    for (auto& l : edge_length) l = length(rng);
    const Ends at = random_ends(rng, n, 1, 0);
    const Ends vehicle{{at[0].node, (edge_length[at[0].node.index()] - 40) / 10}};
    Ends segment = random_ends(rng, n, 2, 0);
    const auto all = all_segment_paths(wg, vehicle, segment, AllowAll{}, AllowAll{});
    for (const auto method : {0, 1, 2}) {
      if (method == 0) {
        Dijkstra<StaticDigraph, std::int64_t> d(wg.graph);
        REQUIRE(d.run(wg.weight, vehicle, segment) == !all.empty());
        if (!all.empty()) CHECK(d.target_cost() == all.front().cost);
      } else if (method == 1) {
        KShortestPathsQuery<StaticDigraph, std::int64_t> q(wg.graph);
        const auto got = q.run(wg.weight, vehicle, segment, 3);
        REQUIRE(got.size() == std::min<std::size_t>(3, all.size()));
        for (std::size_t i = 0; i < got.size(); ++i) CHECK(got[i].cost == all[i].cost);
      } else {
        AlternativesQuery<StaticDigraph, std::int64_t> q(wg.graph);
        AlternativesOptions o;
        o.method = AlternativesMethod::exact_filter;
        o.k = 1;
        const auto got = q.run(wg.weight, wg.weight, vehicle, segment, o);
        REQUIRE(got.size() == (all.empty() ? 0u : 1u));
        if (!all.empty()) CHECK(got.cost(0) == all.front().cost);
      }
    }
    checked += all.empty() ? 0 : 1;
  }
  CHECK(checked > 300);
}

TEST_CASE("edge-to-segment alternatives (exact filter) equal the definition with offsets") {
  std::mt19937_64 rng(6262);
  using dynroute::testing::SegmentPath;
  std::size_t with_three = 0;
  for (int round = 0; round < 400; ++round) {
    const auto wg = random_graph(rng, {4, 8, 3.0, 1000000});
    const Ends sources = random_ends(rng, wg.graph.num_nodes(), 2, 1000);
    const Ends targets = random_ends(rng, wg.graph.num_nodes(), 2, 1000);
    AlternativesOptions o;
    o.method = AlternativesMethod::exact_filter;
    o.k = 3;
    o.theta = 0.4;
    o.max_stretch = 1e18;
    AlternativesQuery<StaticDigraph, std::int64_t> q(wg.graph);
    const auto got = q.run(wg.weight, wg.weight, sources, targets, o);
    const auto all = all_segment_paths(wg, sources, targets, AllowAll{}, AllowAll{});
    std::vector<const dynroute::testing::SegmentPath*> kept;
    for (const auto& p : all) {
      if (kept.size() == o.k) break;
      bool ok = true;
      for (const auto* k : kept) {
        ok = ok && similarity(p.arcs, p.source, p.target, k->arcs, k->source, k->target,
                              wg.weight) <= o.theta;
      }
      if (ok) kept.push_back(&p);
    }
    REQUIRE(got.size() == kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) CHECK(got.cost(i) == kept[i]->cost);
    with_three += kept.size() == 3 ? 1 : 0;
  }
  CHECK(with_three > 50);
}

TEST_CASE("edge-to-segment ESX and penalty: valid, dissimilar paths, the first a shortest one") {
  std::mt19937_64 rng(7373);
  std::size_t with_three = 0;
  for (int round = 0; round < 300; ++round) {
    const auto wg = io::make_grid(6 + round % 5, 6 + round % 4);
    const std::size_t n = wg.graph.num_nodes();
    // Endpoint counts vary from query to query (the view's arc count with them).
    const Ends sources = random_ends(rng, n, 1 + round % 3, 500);
    const Ends targets = random_ends(rng, n, 1 + (round / 3) % 3, 500);
    AlternativesQuery<StaticDigraph, std::int64_t> alt(wg.graph);
    Dijkstra<StaticDigraph, std::int64_t> d(wg.graph);
    REQUIRE(d.run(wg.weight, sources, targets));
    for (auto method : {AlternativesMethod::esx, AlternativesMethod::penalty}) {
      CAPTURE(to_string(method));
      AlternativesOptions o;
      o.method = method;
      o.k = 3;
      o.theta = 0.5;
      std::vector<std::vector<ArcId>> first_run;
      for (int repeat = 0; repeat < 2; ++repeat) {  // the second run reuses the scratch
        const auto got = alt.run(wg.weight, wg.weight, sources, targets, o);
        REQUIRE(got.size() >= 1);
        CHECK(got.cost(0) == d.target_cost());
        std::vector<std::vector<ArcId>> paths;
        for (std::size_t i = 0; i < got.size(); ++i) {
          check_segment_path(wg, got[i], sources, targets, AllowAll{}, AllowAll{});
          CHECK(got.stretch(i) <= o.max_stretch);
          for (std::size_t j = 0; j < i; ++j) {
            const double want =
                similarity(arcs_of(got[i]), got[i].nodes.front(), got[i].nodes.back(),
                           arcs_of(got[j]), got[j].nodes.front(), got[j].nodes.back(), wg.weight);
            CHECK(want <= 0.5);
            CHECK(got.similarity(i, j) == doctest::Approx(want));
          }
          paths.push_back(arcs_of(got[i]));
        }
        if (repeat == 0) first_run = paths;
        CHECK(paths == first_run);  // reuse changes nothing
        with_three += got.size() == 3 ? 1 : 0;
      }
      // The same object, another endpoint set in between, then this one again: the same answer.
      alt.run(wg.weight, wg.weight, Ends{{NodeId(0), 7}}, Ends{{NodeId(1), 0}, {NodeId(2), 3}}, o);
      const auto again = alt.run(wg.weight, wg.weight, sources, targets, o);
      std::vector<std::vector<ArcId>> paths;
      for (std::size_t i = 0; i < again.size(); ++i) paths.push_back(arcs_of(again[i]));
      CHECK(paths == first_run);
    }
  }
  CHECK(with_three > 600);
}

TEST_CASE("a reused query object answers like a fresh one, query after query") {
  std::mt19937_64 rng(777000);
  const auto wg = io::make_grid(15, 15);
  const auto& g = wg.graph;
  Dijkstra<StaticDigraph, std::int64_t> dijkstra(g);
  KShortestPathsQuery<StaticDigraph, std::int64_t> ksp(g);
  AlternativesQuery<StaticDigraph, std::int64_t> alt(g);
  std::uniform_int_distribution<std::uint32_t> pick(0, 224);
  for (int q = 0; q < 300; ++q) {
    const NodeId s(pick(rng)), t(pick(rng));
    const std::size_t k = 1 + q % 6;
    const auto fresh = k_shortest_paths(g, wg.weight, s, t, k);
    const auto reused = ksp.run(wg.weight, s, t, k);
    REQUIRE(reused.size() == fresh.paths.size());
    for (std::size_t i = 0; i < reused.size(); ++i) CHECK(reused[i].cost == fresh.costs[i]);
    REQUIRE(dijkstra.run(wg.weight, s, t));
    CHECK(dijkstra.target_cost() == fresh.costs.front());
    AlternativesOptions o;
    o.method = static_cast<AlternativesMethod>(q % 3);
    const auto a_fresh = alternatives(g, wg.weight, s, t, o);
    const auto a_reused = alt.run(wg.weight, wg.weight, s, t, o);
    REQUIRE(a_reused.size() == a_fresh.paths.size());
    for (std::size_t i = 0; i < a_reused.size(); ++i) {
      CHECK(a_reused[i].to_path() == a_fresh.paths[i]);
      for (std::size_t j = 0; j < a_reused.size(); ++j)
        CHECK(a_reused.similarity(i, j) == a_fresh.similarity[i][j]);
    }
  }
}

TEST_CASE("k = 1 costs the shortest path; the enumeration's first path has the same cost") {
  std::mt19937_64 rng(31337);
  for (int round = 0; round < 500; ++round) {
    const auto wg = random_graph(rng, {1, 8, 2.0, 5});
    const NodeId s(static_cast<std::uint32_t>(rng() % wg.graph.num_nodes()));
    const NodeId t(static_cast<std::uint32_t>(rng() % wg.graph.num_nodes()));
    KShortestPathsQuery<StaticDigraph, std::int64_t> q(wg.graph);
    const auto all = all_simple_paths(wg, s, t, AllowAll{}, AllowAll{});
    const auto one = q.run(wg.weight, s, t, 1);
    REQUIRE(one.size() == (all.empty() ? 0u : 1u));
    if (all.empty()) continue;
    const auto best = std::min_element(all.begin(), all.end())->first;
    CHECK(one[0].cost == best);
    auto lazy = q.enumerate(wg.weight, s, t);
    CHECK(lazy.next()->cost == best);
  }
}

TEST_CASE("mandatory nodes: exactly the simple paths visiting them in order, against enumeration") {
  std::mt19937_64 rng(8888);
  std::size_t nonempty = 0;
  for (int round = 0; round < 600; ++round) {
    const auto wg = random_graph(rng, {3, 8, 3.0, 6});
    const std::size_t n = wg.graph.num_nodes();
    const NodeId s(static_cast<std::uint32_t>(rng() % n)), t(static_cast<std::uint32_t>(rng() % n));
    const auto every = all_simple_paths(wg, s, t, AllowAll{}, AllowAll{});
    std::vector<NodeId> mandatory{NodeId(static_cast<std::uint32_t>(rng() % n))};
    if (round % 2 == 0) mandatory.push_back(NodeId(static_cast<std::uint32_t>(rng() % n)));
    if (round % 5 == 0) mandatory.insert(mandatory.begin(), s);
    if (round % 7 == 0) mandatory.push_back(t);
    auto visits_in_order = [&](NodeId first, const std::vector<ArcId>& arcs) {
      std::size_t next = 0;
      if (!mandatory.empty() && mandatory[0] == first) next = 1;
      for (ArcId a : arcs) {
        if (next < mandatory.size() && wg.graph.head(a) == mandatory[next]) ++next;
      }
      return next == mandatory.size();
    };
    const std::size_t k = 6;
    const auto got = k_shortest_paths_through_nodes(wg.graph, wg.weight, s, mandatory, t, k);
    CHECK_FALSE(got.budget_exhausted);
    std::vector<std::int64_t> want;
    for (const auto& [cost, arcs] : every)
      if (visits_in_order(s, arcs)) want.push_back(cost);
    std::sort(want.begin(), want.end());
    want.resize(std::min(want.size(), k));
    CHECK(got.costs == want);
    for (const auto& p : got.paths) {
      CHECK(std::set<NodeId>(p.nodes.begin(), p.nodes.end()).size() == p.nodes.size());
      CHECK(visits_in_order(p.nodes.front(), p.arcs));
      CHECK(p.nodes.front() == s);
      CHECK(p.nodes.back() == t);
      std::int64_t sum = 0;
      for (std::size_t i = 0; i < p.arcs.size(); ++i) {
        CHECK(wg.graph.tail(p.arcs[i]) == p.nodes[i]);
        CHECK(wg.graph.head(p.arcs[i]) == p.nodes[i + 1]);
        sum += wg.weight[p.arcs[i]];
      }
      CHECK(sum == p.cost);
    }
    nonempty += got.paths.empty() ? 0 : 1;
  }
  MESSAGE(nonempty << " of 600 queries had a path through the mandatory nodes");
  CHECK(nonempty > 100);
}

TEST_CASE("bad endpoints throw, naming the value") {
  const auto wg = io::make_grid(3, 3);
  Dijkstra<StaticDigraph, std::int64_t> d(wg.graph);
  KShortestPathsQuery<StaticDigraph, std::int64_t> q(wg.graph);
  const Ends ok{{NodeId(0), 0}};
  CHECK_THROWS_WITH_AS(d.run(wg.weight, Ends{{NodeId(0), -5}}, ok),
                       "source #0 (node 0) has offset -5; offsets must be >= 0 and finite (at "
                       "most max / 4)",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(d.run(wg.weight, ok, Ends{{NodeId(1), 0}, {NodeId(1), 2}}),
                       "target node 1 is listed twice; give each node once", InvalidArgument);
  CHECK_THROWS_WITH_AS(q.run(wg.weight, Ends{{NodeId(9), 0}}, ok, 3),
                       "source node 9 is out of range: the graph has 9 nodes", InvalidArgument);
  Dijkstra<StaticDigraph, double> fd(wg.graph);
  const std::vector<Endpoint<double>> inf_end{{NodeId(2), HUGE_VAL}};
  CHECK_THROWS_WITH_AS(fd.run(wg.weight, std::vector<Endpoint<double>>{{NodeId(0), 0.0}}, inf_end),
                       "target #0 (node 2) has offset inf; offsets must be >= 0 and finite",
                       InvalidArgument);
  const std::vector<Endpoint<double>> nan_end{{NodeId(2), std::nan("")}};
  const std::vector<Endpoint<double>> src{{NodeId(0), 0.0}};
  CHECK_THROWS_WITH_AS(fd.run(wg.weight, src, nan_end),
                       "target #0 (node 2) has offset NaN; offsets must be >= 0 and finite",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(
      k_shortest_paths_through_nodes(wg.graph, wg.weight, NodeId(0), {NodeId(12)}, NodeId(8), 2),
      "mandatory node #0 (12) is out of range: the graph has 9 nodes", InvalidArgument);
}

TEST_CASE("random_reachable_pairs: reproducible, s != t, t reachable, checked") {
  std::mt19937_64 rng(99);
  for (int round = 0; round < 100; ++round) {
    const auto wg = random_graph(rng, {2, 8, 1.5, 9});
    const auto fw = dynroute::testing::floyd_warshall(wg.graph, wg.weight, AllowAll{}, AllowAll{});
    bool any = false;
    for (std::size_t s = 0; s < fw.size(); ++s)
      for (std::size_t t = 0; t < fw.size(); ++t)
        any = any || (s != t && fw[s][t] != dynroute::testing::unreachable);
    if (!any) {
      CHECK_THROWS_AS(random_reachable_pairs(wg.graph, wg.weight, 3, 1), InvalidArgument);
      continue;
    }
    const auto a = random_reachable_pairs(wg.graph, wg.weight, 50, 1234);
    CHECK(a == random_reachable_pairs(wg.graph, wg.weight, 50, 1234));
    REQUIRE(a.size() == 50);
    std::set<std::pair<NodeId, NodeId>> distinct(a.begin(), a.end());
    for (const auto& [s, t] : a) {
      CHECK(s != t);
      CHECK(fw[s.index()][t.index()] != dynroute::testing::unreachable);
    }
    if (distinct.size() > 3) CHECK(a != random_reachable_pairs(wg.graph, wg.weight, 50, 4321));
  }
  const auto one = io::make_grid(1, 1);
  CHECK_THROWS_WITH_AS(random_reachable_pairs(one.graph, one.weight, 5, 1),
                       "random_reachable_pairs: the graph has 1 nodes; need at least two",
                       InvalidArgument);
}

TEST_CASE("the penalty method stops once a path keeps coming back; A* stops at its bound") {
  // A chain 0 -> 1 -> ... -> 9: exactly one path. Without the early stop the penalty method
  // would run all max_iterations (200) searches.
  std::vector<ArcEnds> arcs;
  std::vector<std::int64_t> w;
  for (std::uint32_t v = 0; v + 1 < 10; ++v) {
    arcs.push_back({NodeId(v), NodeId(v + 1)});
    w.push_back(3);
  }
  const auto chain = make_weighted_graph<std::int64_t>(10, arcs, w);
  AlternativesOptions o;
  o.method = AlternativesMethod::penalty;
  const auto got = alternatives(chain.graph, chain.weight, NodeId(0), NodeId(9), o);
  CHECK(got.paths.size() == 1);
  // ceil(log 10 / log 1.5) + 1 = 7 finds of the one path: the tree's and six searches.
  CHECK(got.searches == 7);
  CHECK_FALSE(got.budget_exhausted);
  AStar<StaticDigraph, std::int64_t> astar(chain.graph);
  auto zero = [](NodeId) { return 0; };
  CHECK_FALSE(astar.run(chain.weight, zero, NodeId(0), NodeId(9), AllowAll{}, AllowAll{}, 26));
  CHECK(astar.stopped_at() == 27);  // the first key over the bound: node 9 at 27
  CHECK(astar.run(chain.weight, zero, NodeId(0), NodeId(9), AllowAll{}, AllowAll{}, 27));
  CHECK(astar.stopped_at() == std::numeric_limits<std::int64_t>::max());  // did not give up
  CHECK_FALSE(astar.run(chain.weight, zero, NodeId(0), NodeId(9), AllowAll{}, AllowAll{}, 13));
  CHECK(astar.stopped_at() == 15);  // node 5 at 15 was the first over 13
  CHECK_FALSE(astar.run(chain.weight, zero, NodeId(9), NodeId(0)));  // unreachable, no bound
  CHECK(astar.stopped_at() == std::numeric_limits<std::int64_t>::max());
}

TEST_CASE("ESX never excludes its way into a cut: a bridge stays, every path crosses it") {
  // Two ladders joined by one bridge arc 4 -> 5: every 0 -> 9 path uses it, and ESX, which
  // excludes the longest shared arcs first, must put the bridge back instead of failing.
  std::vector<ArcEnds> arcs;
  std::vector<std::int64_t> w;
  auto add = [&](std::uint32_t u, std::uint32_t v, std::int64_t weight) {
    arcs.push_back({NodeId(u), NodeId(v)});
    w.push_back(weight);
  };
  add(0, 1, 1), add(0, 2, 2), add(1, 3, 1), add(2, 3, 2), add(1, 2, 1), add(3, 4, 1);
  add(4, 5, 100);  // the bridge, by far the longest arc
  add(5, 6, 1), add(5, 7, 2), add(6, 8, 1), add(7, 8, 2), add(8, 9, 1), add(6, 7, 1);
  const auto g = make_weighted_graph<std::int64_t>(10, arcs, w);
  AlternativesOptions o;
  o.method = AlternativesMethod::esx;
  o.theta = 0.99;  // dissimilar enough unless identical: the bridge alone is 100 / 104
  o.k = 4;
  const auto got = alternatives(g.graph, g.weight, NodeId(0), NodeId(9), o);
  REQUIRE(got.paths.size() >= 2);
  for (const auto& p : got.paths) {
    CHECK(std::find(p.arcs.begin(), p.arcs.end(), *g.graph.out_arcs(NodeId(4)).begin()) !=
          p.arcs.end());
  }
  CHECK(got.searches < 20);
}

}  // namespace test_queries
