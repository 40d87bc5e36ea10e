// Every search against brute-force oracles (Floyd-Warshall, Bellman-Ford) on many small random
// multigraphs with fixed seeds: parallel arcs, self-loops, zero weights, ties, unreachable pairs.
#include <doctest/doctest.h>

#include <random>

#include "dynroute/dynroute.hpp"
#include "support/random_graphs.hpp"

namespace test_search {

using namespace dynroute;
using dynroute::testing::unreachable;

namespace {

constexpr int graphs_per_test = 1500;

// A path is valid if its arcs chain from s to t, its nodes match, the filters allow it, and its
// cost is the sum of its arc weights.
template <class W, class AF = AllowAll, class NF = AllowAll>
void check_path(const StaticDigraph& g, const W& w, const Path<std::int64_t>& p, NodeId s, NodeId t,
                const AF& arc_ok = {}, const NF& node_ok = {}) {
  REQUIRE(p.nodes.size() == p.arcs.size() + 1);
  CHECK(p.nodes.front() == s);
  CHECK(p.nodes.back() == t);
  std::int64_t sum = 0;
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    CHECK(g.tail(p.arcs[i]) == p.nodes[i]);
    CHECK(g.head(p.arcs[i]) == p.nodes[i + 1]);
    CHECK(arc_ok(p.arcs[i]));
    CHECK(node_ok(p.nodes[i + 1]));
    sum += w(p.arcs[i]);
  }
  CHECK(sum == p.cost);
}

struct RandomFilters {
  std::vector<bool> arc_ok, node_ok;
  bool arc(ArcId a) const { return arc_ok[a.index()]; }
  bool node(NodeId v) const { return node_ok[v.index()]; }
};

RandomFilters random_filters(std::mt19937_64& rng, const StaticDigraph& g, double p_arc,
                             double p_node) {
  std::bernoulli_distribution drop_arc(p_arc), drop_node(p_node);
  RandomFilters f;
  for (std::size_t a = 0; a < g.num_arcs(); ++a) f.arc_ok.push_back(!drop_arc(rng));
  for (std::size_t v = 0; v < g.num_nodes(); ++v) f.node_ok.push_back(!drop_node(rng));
  return f;
}

}  // namespace

TEST_CASE("oracles agree with each other (Floyd-Warshall vs Bellman-Ford)") {
  std::mt19937_64 rng(11);
  for (int round = 0; round < 300; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const auto fw = dynroute::testing::floyd_warshall(wg.graph, wg.weight, AllowAll{}, AllowAll{});
    for (std::uint32_t s = 0; s < wg.graph.num_nodes(); ++s) {
      CHECK(dynroute::testing::bellman_ford(wg.graph, wg.weight, NodeId(s)) == fw[s]);
    }
  }
}

TEST_CASE("Dijkstra, A*, bidirectional Dijkstra match Floyd-Warshall on random graphs") {
  std::mt19937_64 rng(20261214);
  int reachable_pairs = 0, unreachable_pairs = 0;
  for (int round = 0; round < graphs_per_test; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const auto oracle = dynroute::testing::floyd_warshall(g, wg.weight, AllowAll{}, AllowAll{});
    Dijkstra<StaticDigraph, std::int64_t> dij(g);  // reused across every pair of the graph
    AStar<StaticDigraph, std::int64_t> astar(g);
    BidirectionalDijkstra<StaticDigraph, std::int64_t> bidir(g);
    std::uniform_real_distribution<double> lambda(0.0, 1.0);
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const NodeId S(s), T(t);
        const std::int64_t want = oracle[s][t];
        // A consistent potential: a fraction of the exact distance to t (huge where t is
        // unreachable).
        const double scale = lambda(rng);
        auto h = [&](NodeId v) {
          const std::int64_t d = oracle[v.index()][t];
          return d == unreachable ? std::int64_t{1} << 40
                                  : static_cast<std::int64_t>(scale * static_cast<double>(d));
        };
        const auto p1 = dij.shortest_path(wg.weight, S, T);
        const auto p2 = astar.shortest_path(wg.weight, h, S, T);
        const auto p3 = bidir.shortest_path(wg.weight, S, T);
        if (want == unreachable) {
          ++unreachable_pairs;
          CHECK_FALSE(p1.has_value());
          CHECK_FALSE(p2.has_value());
          CHECK_FALSE(p3.has_value());
          continue;
        }
        ++reachable_pairs;
        REQUIRE(p1.has_value());
        REQUIRE(p2.has_value());
        REQUIRE(p3.has_value());
        CHECK(p1->cost == want);
        CHECK(p2->cost == want);
        CHECK(p3->cost == want);
        check_path(g, wg.weight, *p1, S, T);
        check_path(g, wg.weight, *p2, S, T);
        check_path(g, wg.weight, *p3, S, T);
      }
    }
  }
  MESSAGE(reachable_pairs << " reachable and " << unreachable_pairs
                          << " unreachable pairs checked");
  CHECK(reachable_pairs > 10000);
  CHECK(unreachable_pairs > 1000);
}

TEST_CASE("full trees and reverse trees match Bellman-Ford and Floyd-Warshall") {
  std::mt19937_64 rng(7);
  for (int round = 0; round < graphs_per_test; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const auto oracle = dynroute::testing::floyd_warshall(g, wg.weight, AllowAll{}, AllowAll{});
    Dijkstra<StaticDigraph, std::int64_t> dij(g);
    ReverseShortestPathTree<StaticDigraph, std::int64_t> rtree(g);
    for (std::uint32_t r = 0; r < g.num_nodes(); ++r) {
      const NodeId R(r);
      dij.grow_tree(wg.weight, R);
      rtree.build(wg.weight, R);
      const auto bf = dynroute::testing::bellman_ford(g, wg.weight, R);
      for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
        const NodeId V(v);
        CHECK(dij.reached(V) == (bf[v] != unreachable));
        CHECK(rtree.reaches_target(V) == (oracle[v][r] != unreachable));
        if (bf[v] != unreachable) {
          CHECK(dij.distance(V) == bf[v]);
          check_path(g, wg.weight, dij.path_to(V), R, V);
        }
        if (oracle[v][r] != unreachable) {
          CHECK(rtree.distance_to_target(V) == oracle[v][r]);
          const auto p = rtree.path_from(V);
          CHECK(p.cost == oracle[v][r]);
          check_path(g, wg.weight, p, V, R);
        }
      }
    }
  }
}

TEST_CASE("a reverse tree guided by forward distances: exact where settled, bounded elsewhere") {
  // The k-shortest-paths use: potential p(v) = min(dist(s, v), dist(s, t)), grown until s is
  // settled, then to key limits. Settled distances must stay exact, max(0, radius - p(v)) must
  // bound every other node's distance, and a key limit must settle every node under it.
  std::mt19937_64 rng(11);
  std::size_t settled = 0, reachable = 0;
  for (int round = 0; round < graphs_per_test; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {2, 12, 2.5, 9});
    const StaticDigraph& g = wg.graph;
    const auto oracle = dynroute::testing::floyd_warshall(g, wg.weight, AllowAll{}, AllowAll{});
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(g.num_nodes() - 1));
    const NodeId s(pick(rng)), t(pick(rng));
    if (oracle[s.index()][t.index()] == unreachable) continue;
    Dijkstra<StaticDigraph, std::int64_t> forward(g);
    forward.grow_tree(wg.weight, s);
    const std::int64_t d_st = forward.distance(t);
    auto p = [&](NodeId v) { return std::min(forward.distance(v), d_st); };
    ReverseShortestPathTree<StaticDigraph, std::int64_t> tree(g);
    tree.start(wg.weight, t, AllowAll{}, AllowAll{}, p);
    REQUIRE(tree.settle(wg.weight, s, AllowAll{}, AllowAll{}, p));
    for (const std::int64_t extra : {0, 3, 9}) {
      const std::int64_t limit = d_st + extra;
      if (extra > 0) tree.settle(wg.weight, NodeId::invalid(), AllowAll{}, AllowAll{}, p, limit);
      CHECK((tree.complete() || tree.radius() > limit || extra == 0));
      for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
        const NodeId V(v);
        const std::int64_t d = oracle[v][t.index()];
        if (tree.settled(V)) {
          REQUIRE(d != unreachable);
          CHECK(tree.distance_to_target(V) == d);
          check_path(g, wg.weight, tree.path_from(V), V, t);
        } else if (d != unreachable) {
          CHECK(std::max<std::int64_t>(0, tree.radius() - p(V)) <= d);
          if (extra > 0) CHECK(d + p(V) > limit);  // under the limit means settled
        }
      }
    }
    for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
      settled += tree.settled(NodeId(v));
      reachable += oracle[v][t.index()] != unreachable;
    }
  }
  MESSAGE(settled << " of " << reachable << " nodes that reach t settled");
  CHECK(settled < reachable);  // the guidance leaves nodes off the corridor alone
}

TEST_CASE("a guided reverse tree on tied floating-point weights stays a tree") {
  // Weights in steps of 0.1, so equal-cost paths round differently: a settled node must keep
  // its arc (no cycles), and distances agree with Bellman-Ford to rounding.
  std::mt19937_64 rng(12);
  for (int round = 0; round < 500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {2, 12, 3.0, 4});
    const StaticDigraph& g = wg.graph;
    ArcArray<double> w(g.num_arcs());
    for (std::size_t a = 0; a < g.num_arcs(); ++a)
      w[ArcId(static_cast<std::uint32_t>(a))] =
          0.1 * static_cast<double>(wg.weight[ArcId(static_cast<std::uint32_t>(a))]) + 0.1;
    const NodeId s(0), t(static_cast<std::uint32_t>(g.num_nodes() - 1));
    Dijkstra<StaticDigraph, double> forward(g), backward_check(g);
    forward.grow_tree(w, s);
    if (!forward.reached(t)) continue;
    auto p = [&](NodeId v) { return std::min(forward.distance(v), forward.distance(t)); };
    ReverseShortestPathTree<StaticDigraph, double> tree(g), plain(g);
    tree.start(w, t, AllowAll{}, AllowAll{}, p);
    tree.settle(w, NodeId::invalid(), AllowAll{}, AllowAll{}, p);
    plain.build(w, t);
    for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
      const NodeId V(v);
      REQUIRE(tree.settled(V) == plain.settled(V));
      if (!tree.settled(V)) continue;
      CHECK(tree.distance_to_target(V) ==
            doctest::Approx(plain.distance_to_target(V)).epsilon(1e-12));
      const auto path = tree.path_from(V);  // would not end on a cycle
      CHECK(path.nodes.size() <= g.num_nodes());
      CHECK(path.nodes.back() == t);
    }
  }
}

TEST_CASE("a guided reverse tree grown in steps never rewrites a settled label") {
  // As the k-shortest-paths engine grows it: to s, then to key limits step by step. With weights
  // in steps of 0.3, an equal-cost path found later can round an ulp lower; a settled node must
  // keep its distance and its arc (else its arc could close a cycle).
  std::mt19937_64 rng(1000);
  std::size_t steps_checked = 0;
  for (int round = 0; round < 20000; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {3, 12, 3.0, 9});
    const StaticDigraph& g = wg.graph;
    ArcArray<double> w(g.num_arcs());
    for (std::uint32_t a = 0; a < g.num_arcs(); ++a) {
      w[ArcId(a)] = 0.3 * static_cast<double>(wg.weight[ArcId(a)]);
    }
    const NodeId s(0), t(static_cast<std::uint32_t>(g.num_nodes() - 1));
    Dijkstra<StaticDigraph, double> forward(g);
    forward.grow_tree(w, s);
    if (!forward.reached(t)) continue;
    const double d_st = forward.distance(t);
    auto p = [&](NodeId v) { return std::min(forward.distance(v), d_st); };
    ReverseShortestPathTree<StaticDigraph, double> tree(g);
    tree.start(w, t, AllowAll{}, AllowAll{}, p);
    tree.settle(w, s, AllowAll{}, AllowAll{}, p);
    std::vector<std::pair<double, ArcId>> kept(g.num_nodes(), {-1.0, ArcId::invalid()});
    for (int step = 1; step <= 12; ++step) {
      for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
        const NodeId V(v);
        if (!tree.settled(V)) continue;
        if (kept[v].first >= 0) {
          CHECK(tree.distance_to_target(V) == kept[v].first);
          CHECK(tree.next_arc(V) == kept[v].second);
          ++steps_checked;
        }
        kept[v] = {tree.distance_to_target(V), tree.next_arc(V)};
      }
      tree.settle(w, NodeId::invalid(), AllowAll{}, AllowAll{}, p, d_st + 0.3 * step);
    }
  }
  CHECK(steps_checked > 10000);
}

TEST_CASE("arc and node filters are honoured by every search") {
  std::mt19937_64 rng(99);
  int checked = 0;
  for (int round = 0; round < graphs_per_test; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const RandomFilters f = random_filters(rng, g, 0.25, 0.2);
    auto arc_ok = [&](ArcId a) { return f.arc(a); };
    auto node_ok = [&](NodeId v) { return f.node(v); };
    const auto oracle = dynroute::testing::floyd_warshall(g, wg.weight, arc_ok, node_ok);
    Dijkstra<StaticDigraph, std::int64_t> dij(g);
    BidirectionalDijkstra<StaticDigraph, std::int64_t> bidir(g);
    AStar<StaticDigraph, std::int64_t> astar(g);
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const NodeId S(s), T(t);
        // The source is exempt from the node filter; a forbidden target is unreachable (unless s ==
        // t).
        const std::int64_t want = (s != t && !f.node(T)) ? unreachable : oracle[s][t];
        const auto p1 = dij.shortest_path(wg.weight, S, T, arc_ok, node_ok);
        const auto p2 = bidir.shortest_path(wg.weight, S, T, arc_ok, node_ok);
        const auto p3 = astar.shortest_path(
            wg.weight, [](NodeId) { return 0; }, S, T, arc_ok, node_ok);
        CHECK(p1.has_value() == (want != unreachable));
        CHECK(p2.has_value() == (want != unreachable));
        CHECK(p3.has_value() == (want != unreachable));
        if (want == unreachable || !p1 || !p2 || !p3) continue;
        ++checked;
        CHECK(p1->cost == want);
        CHECK(p2->cost == want);
        CHECK(p3->cost == want);
        check_path(g, wg.weight, *p1, S, T, arc_ok, node_ok);
        check_path(g, wg.weight, *p2, S, T, arc_ok, node_ok);
        check_path(g, wg.weight, *p3, S, T, arc_ok, node_ok);
      }
    }
  }
  CHECK(checked > 5000);
}

TEST_CASE("ReachCheck agrees with Floyd-Warshall under filters, whatever the hint") {
  std::mt19937_64 rng(2718);
  dynroute::detail::ReachCheck<StaticDigraph> check;  // one for all: its marks must not carry over
  std::size_t reached = 0, cut = 0;
  for (int round = 0; round < graphs_per_test; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {1, 12, 1.6, 9});
    const StaticDigraph& g = wg.graph;
    const RandomFilters f = random_filters(rng, g, 0.3, 0.2);
    auto arc_ok = [&](ArcId a) { return f.arc(a); };
    auto node_ok = [&](NodeId v) { return f.node(v); };
    const auto oracle = dynroute::testing::floyd_warshall(g, wg.weight, arc_ok, node_ok);
    // A hint by node: one of its out-arcs, an arc elsewhere in the graph (to be ignored) or none.
    std::vector<ArcId> hint(g.num_nodes(), ArcId::invalid());
    std::uniform_int_distribution<std::uint32_t> any_arc(
        0, std::max<std::uint32_t>(1, g.num_arcs()) - 1);
    for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
      const auto out = g.out_arcs(NodeId(v));
      const std::uint32_t kind = any_arc(rng) % 3;
      if (kind == 0 && !out.empty()) hint[v] = *out.begin();
      if (kind == 1 && g.num_arcs() > 0) hint[v] = ArcId(any_arc(rng));
    }
    auto first_arc = [&](NodeId v) { return hint[v.index()]; };
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const NodeId S(s), T(t);
        const bool want = s == t || (f.node(T) && oracle[s][t] != unreachable);
        CAPTURE(round);
        CAPTURE(s);
        CAPTURE(t);
        CHECK(check.reaches(g, S, T, arc_ok, node_ok, first_arc) == want);
        (want ? reached : cut) += s == t ? 0 : 1;
      }
    }
  }
  MESSAGE(reached << " pairs reachable, " << cut << " cut apart");
  CHECK(reached > 5000);
  CHECK(cut > 5000);
}

TEST_CASE("ReachCheck's work: a cut seen from its small side, a hinted path followed first") {
  dynroute::detail::ReachCheck<StaticDigraph> check;
  auto no_hint = [](NodeId) { return ArcId::invalid(); };
  auto any_node = [](NodeId) { return true; };
  SUBCASE("s on a cycle of 500 nodes, t reached only from a node nothing reaches") {
    std::vector<ArcEnds> arcs;
    for (std::uint32_t v = 0; v < 500; ++v) arcs.push_back({NodeId(v), NodeId((v + 1) % 500)});
    arcs.push_back({NodeId(500), NodeId(501)});  // t = 501, its one way in from 500
    const StaticDigraph g(502, arcs);
    std::size_t asked = 0;
    auto arc_ok = [&](ArcId) { return ++asked, true; };
    CHECK_FALSE(check.reaches(g, NodeId(0), NodeId(501), arc_ok, any_node, no_hint));
    CHECK(asked <= 8);  // the backward side runs out after node 500; not 500 forward steps
  }
  SUBCASE("the forward side takes the hinted arc first, wherever it is listed") {
    // s = 0 has arcs to 3 (listed first), 1 and 2, which all lead to 4; t = 9 has its one way
    // in from 8, which nothing reaches. Forward from 0, then backward from 9, then forward from
    // the node the first forward step put on top.
    const std::vector<ArcEnds> arcs = {{NodeId(0), NodeId(3)}, {NodeId(0), NodeId(1)},
                                       {NodeId(0), NodeId(2)}, {NodeId(1), NodeId(4)},
                                       {NodeId(2), NodeId(4)}, {NodeId(3), NodeId(4)},
                                       {NodeId(8), NodeId(9)}};
    const StaticDigraph g(10, arcs);
    std::vector<std::uint32_t> tails;  // of the arcs asked, in order
    auto arc_ok = [&](ArcId a) { return tails.push_back(g.tail(a).value()), true; };
    const ArcId to_3 = *g.out_arcs(NodeId(0)).begin();
    REQUIRE(g.head(to_3) == NodeId(3));
    auto hint = [&](NodeId v) { return v == NodeId(0) ? to_3 : ArcId::invalid(); };
    CHECK_FALSE(check.reaches(g, NodeId(0), NodeId(9), arc_ok, any_node, hint));
    REQUIRE(tails.size() >= 5);
    CHECK(tails[3] == 8);  // the backward side's turn
    CHECK(tails[4] == 3);  // then 3, the hinted arc's head
    tails.clear();
    CHECK_FALSE(check.reaches(g, NodeId(0), NodeId(9), arc_ok, any_node, no_hint));
    REQUIRE(tails.size() >= 5);
    CHECK(tails[4] == 2);  // unhinted, the arc listed last is on top
  }
}

TEST_CASE("query objects reset between queries: interleaved queries equal fresh ones") {
  std::mt19937_64 rng(5);
  for (int round = 0; round < 300; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {20, 40, 2.5, 20});
    Dijkstra<StaticDigraph, std::int64_t> reused(wg.graph);
    std::uniform_int_distribution<std::uint32_t> pick(
        0, static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
    for (int q = 0; q < 20; ++q) {
      const NodeId s(pick(rng)), t(pick(rng));
      Dijkstra<StaticDigraph, std::int64_t> fresh(wg.graph);
      CHECK(reused.shortest_path(wg.weight, s, t) == fresh.shortest_path(wg.weight, s, t));
      // Only the last query's nodes are labelled.
      std::size_t labelled = 0;
      for (std::uint32_t v = 0; v < wg.graph.num_nodes(); ++v)
        labelled += reused.reached(NodeId(v)) ? 1 : 0;
      CHECK(labelled == reused.touched_nodes().size());
    }
  }
}

TEST_CASE("floating-point weights: searches agree on random graphs") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int round = 0; round < 500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng, {2, 12, 2.5, 1});
    ArcArray<double> w(wg.graph.num_arcs());
    for (auto& x : w) x = u(rng);
    Dijkstra<StaticDigraph, double> dij(wg.graph);
    BidirectionalDijkstra<StaticDigraph, double> bidir(wg.graph);
    for (std::uint32_t s = 0; s < wg.graph.num_nodes(); ++s) {
      dij.grow_tree(w, NodeId(s));
      for (std::uint32_t t = 0; t < wg.graph.num_nodes(); ++t) {
        const auto p = bidir.shortest_path(w, NodeId(s), NodeId(t));
        CHECK(p.has_value() == dij.reached(NodeId(t)));
        if (p) CHECK(p->cost == doctest::Approx(dij.distance(NodeId(t))).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("bad input to searches throws, naming the value") {
  const auto wg = io::make_grid(2, 2);
  Dijkstra<StaticDigraph, std::int64_t> dij(wg.graph);
  CHECK_THROWS_WITH_AS(dij.shortest_path(wg.weight, NodeId(4), NodeId(0)),
                       "source node 4 is out of range: the graph has 4 nodes", InvalidArgument);
  CHECK_THROWS_WITH_AS(dij.shortest_path(wg.weight, NodeId(0), NodeId(17)),
                       "target node 17 is out of range: the graph has 4 nodes", InvalidArgument);
  CHECK_THROWS_WITH_AS(dij.shortest_path(wg.weight, NodeId::invalid(), NodeId(0)),
                       "source node <invalid> is out of range: the graph has 4 nodes",
                       InvalidArgument);

  ArcArray<double> w(wg.graph.num_arcs(), 1.0);
  w[ArcId(0)] = -2.5;
  Dijkstra<StaticDigraph, double> fdij(wg.graph);
  CHECK_THROWS_WITH_AS(fdij.shortest_path(w, NodeId(0), NodeId(3)),
                       "arc 0 has weight -2.500000; weights must be >= 0 and not NaN",
                       InvalidArgument);
  w[ArcId(0)] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(fdij.shortest_path(w, NodeId(0), NodeId(3)),
                       "arc 0 has weight NaN; weights must be >= 0 and not NaN", InvalidArgument);
  BidirectionalDijkstra<StaticDigraph, double> bd(wg.graph);
  CHECK_THROWS_AS(bd.shortest_path(w, NodeId(0), NodeId(3)), InvalidArgument);

  const StaticDigraph empty;
  Dijkstra<StaticDigraph, double> e(empty);
  CHECK_THROWS_WITH_AS(e.shortest_path(w, NodeId(0), NodeId(0)),
                       "source node 0 is out of range: the graph has 0 nodes", InvalidArgument);
  Dijkstra<StaticDigraph, std::int64_t> unreached(wg.graph);
  CHECK_THROWS_WITH_AS(unreached.path_to(NodeId(2)), "node 2 was not reached by the last search",
                       InvalidArgument);
}

TEST_CASE("s == t is the empty path of cost 0") {
  const auto wg = io::make_grid(3, 3);
  Dijkstra<StaticDigraph, std::int64_t> dij(wg.graph);
  const auto p = dij.shortest_path(wg.weight, NodeId(4), NodeId(4));
  REQUIRE(p);
  CHECK(p->cost == 0);
  CHECK(p->arcs.empty());
  CHECK(p->nodes == std::vector<NodeId>{NodeId(4)});
  BidirectionalDijkstra<StaticDigraph, std::int64_t> bd(wg.graph);
  CHECK(bd.shortest_path(wg.weight, NodeId(4), NodeId(4)) == p);
}

TEST_CASE("grid 300x300 from corner to corner costs 142825 with every search") {
  const auto wg = io::make_grid(300, 300);
  Dijkstra<StaticDigraph, std::int64_t> dij(wg.graph);
  BidirectionalDijkstra<StaticDigraph, std::int64_t> bd(wg.graph);
  const auto p = dij.shortest_path(wg.weight, NodeId(0), NodeId(89999));
  REQUIRE(p);
  CHECK(p->cost == 142825);
  check_path(wg.graph, wg.weight, *p, NodeId(0), NodeId(89999));
  const auto q = bd.shortest_path(wg.weight, NodeId(0), NodeId(89999));
  REQUIRE(q);
  CHECK(q->cost == 142825);
  ReverseShortestPathTree<StaticDigraph, std::int64_t> rt(wg.graph);
  rt.build(wg.weight, NodeId(89999));
  CHECK(rt.distance_to_target(NodeId(0)) == 142825);
}

}  // namespace test_search
