// Landmarks (ALT) against Floyd-Warshall on many small random multigraphs with fixed seeds: the
// bounds never exceed the distances, on the landmark metric and on heavier ones; the potential is
// consistent wherever it must be; A* with it is exact; bad arguments are refused.
#include <doctest/doctest.h>

#include <random>

#include "dynroute/dynroute.hpp"
#include "support/random_graphs.hpp"

namespace test_landmarks {

using namespace dynroute;
using dynroute::testing::unreachable;

namespace {

// The same topology with every weight multiplied by a factor in [1, 3]: a metric >= the lower one.
ArcArray<std::int64_t> heavier(const WeightedGraph<std::int64_t>& wg, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> factor(1, 3);
  ArcArray<std::int64_t> w(wg.graph.num_arcs(), 0);
  for (std::uint32_t a = 0; a < wg.graph.num_arcs(); ++a) {
    w[ArcId(a)] = wg.weight[ArcId(a)] * factor(rng);
  }
  return w;
}

}  // namespace

TEST_CASE("landmark bounds are at most the distances, tight at the landmarks, and consistent") {
  std::mt19937_64 rng(20261221);
  std::size_t bounds = 0, tight = 0, positive = 0, arcs_checked = 0;
  for (int round = 0; round < 1500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const std::size_t n = g.num_nodes();
    const auto lower = dynroute::testing::floyd_warshall(g, wg.weight, AllowAll{}, AllowAll{});
    const auto w = heavier(wg, rng);
    const auto exact = dynroute::testing::floyd_warshall(g, w, AllowAll{}, AllowAll{});
    // Every bound, even toward a target a node cannot reach, stays within the finite distances:
    // A* adds it to distances, and an unreached (infinite) term would overflow.
    std::int64_t longest = 0;
    for (const auto& row : lower) {
      for (std::int64_t d : row) longest = d == unreachable ? longest : std::max(longest, d);
    }
    const std::size_t count = 1 + static_cast<std::size_t>(rng() % std::min<std::size_t>(n, 4));
    const std::uint32_t first = static_cast<std::uint32_t>(rng() % n);
    const Landmarks<StaticDigraph, std::int64_t> lm(g, wg.weight, count, NodeId(first));
    // Distinct landmarks from first's strongly connected component, as many as it allows.
    std::size_t component = 0;
    for (std::uint32_t v = 0; v < n; ++v) {
      component += lower[first][v] != unreachable && lower[v][first] != unreachable ? 1 : 0;
    }
    CHECK(lm.count() == std::min(count, component));
    for (std::size_t i = 0; i < lm.count(); ++i) {
      const NodeId l = lm.nodes()[i];
      CHECK(lower[first][l.index()] != unreachable);
      CHECK(lower[l.index()][first] != unreachable);
      for (std::size_t j = 0; j < i; ++j) CHECK(lm.nodes()[j] != l);
    }
    // Toward a landmark L the bound from v is d(v, L) itself, and from L toward v, d(L, v): each
    // of the two terms is tight at the landmarks.
    for (NodeId l : lm.nodes()) {
      for (std::uint32_t v = 0; v < n; ++v) {
        if (lower[v][l.index()] != unreachable) {
          CHECK(lm.lower_bound(NodeId(v), l) == lower[v][l.index()]);
          ++tight;
        }
        if (lower[l.index()][v] != unreachable) {
          CHECK(lm.lower_bound(l, NodeId(v)) == lower[l.index()][v]);
          ++tight;
        }
      }
    }
    for (std::uint32_t t = 0; t < n; ++t) {
      const auto h = lm.potential(NodeId(t));
      CHECK(h(NodeId(t)) == 0);
      for (std::uint32_t v = 0; v < n; ++v) {
        const std::int64_t b = h(NodeId(v));
        CHECK(b == lm.lower_bound(NodeId(v), NodeId(t)));
        CHECK(b >= 0);
        CHECK(b <= longest);
        ++bounds;
        positive += b > 0 ? 1 : 0;
        if (lower[v][t] != unreachable) {
          CHECK(b <= lower[v][t]);
          CHECK(b <= exact[v][t]);
        }
      }
      // Consistent on every arc whose ends both reach t, on both metrics.
      for (std::uint32_t a = 0; a < g.num_arcs(); ++a) {
        const NodeId u = g.tail(ArcId(a)), v = g.head(ArcId(a));
        if (lower[u.index()][t] == unreachable || lower[v.index()][t] == unreachable) continue;
        CHECK(h(u) <= wg.weight[ArcId(a)] + h(v));
        CHECK(h(u) <= w[ArcId(a)] + h(v));
        ++arcs_checked;
      }
    }
  }
  MESSAGE(bounds << " bounds (" << positive << " above 0), " << tight << " at landmarks, "
                 << arcs_checked << " arcs checked for consistency");
  CHECK(positive > bounds / 4);  // the bounds carry information, not just 0
  CHECK(tight > 5000);
  CHECK(arcs_checked > 40000);
}

TEST_CASE("A* with a landmark potential is exact on the landmark metric and on heavier ones") {
  std::mt19937_64 rng(77);
  std::size_t pairs = 0;
  for (int round = 0; round < 1500; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const std::size_t n = g.num_nodes();
    const auto w = heavier(wg, rng);
    const auto exact = dynroute::testing::floyd_warshall(g, w, AllowAll{}, AllowAll{});
    const Landmarks<StaticDigraph, std::int64_t> lm(g, wg.weight, std::min<std::size_t>(n, 3));
    AStar<StaticDigraph, std::int64_t> astar(g);
    for (std::uint32_t s = 0; s < n; ++s) {
      for (std::uint32_t t = 0; t < n; ++t) {
        const auto p = astar.shortest_path(w, lm.potential(NodeId(t)), NodeId(s), NodeId(t));
        if (exact[s][t] == unreachable) {
          CHECK_FALSE(p.has_value());
          continue;
        }
        REQUIRE(p.has_value());
        CHECK(p->cost == exact[s][t]);
        ++pairs;
      }
    }
  }
  CHECK(pairs > 20000);
}

TEST_CASE("on a grid, landmark A* settles a fraction of what Dijkstra settles") {
  const auto wg = io::make_grid(40, 40);
  const Landmarks<StaticDigraph, std::int64_t> lm(wg.graph, wg.weight, 8);
  CHECK(lm.count() == 8);
  const NodeId s(0), t(40 * 40 - 1);
  Dijkstra<StaticDigraph, std::int64_t> dij(wg.graph);
  AStar<StaticDigraph, std::int64_t> astar(wg.graph);
  const auto d = dij.shortest_path(wg.weight, s, t);
  const auto a = astar.shortest_path(wg.weight, lm.potential(t), s, t);
  REQUIRE(d.has_value());
  REQUIRE(a.has_value());
  CHECK(a->cost == d->cost);
  MESSAGE("A* touched " << astar.touched_count() << " of 1600 nodes");
  CHECK(astar.touched_count() < 800);
  // Random pairs, not only corner to corner: the landmarks must be spread, not eight copies.
  std::mt19937_64 rng(3);
  std::size_t touched = 0, reached = 0;
  for (int pair = 0; pair < 200; ++pair) {
    const NodeId from(static_cast<std::uint32_t>(rng() % 1600));
    const NodeId to(static_cast<std::uint32_t>(rng() % 1600));
    const auto want = dij.shortest_path(wg.weight, from, to);
    for (std::uint32_t v = 0; v < 1600; ++v) reached += dij.reached(NodeId(v)) ? 1 : 0;
    const auto got = astar.shortest_path(wg.weight, lm.potential(to), from, to);
    REQUIRE(want.has_value());
    REQUIRE(got.has_value());
    CHECK(got->cost == want->cost);
    touched += astar.touched_count();
  }
  MESSAGE("200 random pairs: A* touched " << touched << " nodes, Dijkstra reached " << reached);
  CHECK(touched * 4 < reached);
}

TEST_CASE("Landmarks refuses a bad count, node or weight, naming it") {
  const auto wg = io::make_grid(3, 3);
  using L = Landmarks<StaticDigraph, std::int64_t>;
  CHECK_THROWS_WITH_AS(L(wg.graph, wg.weight, 0),
                       "Landmarks: count 0 is outside [1, 9], the number of nodes",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(L(wg.graph, wg.weight, 10),
                       "Landmarks: count 10 is outside [1, 9], the number of nodes",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(L(wg.graph, wg.weight, 2, NodeId(9)),
                       "first landmark search node 9 is out of range: the graph has 9 nodes",
                       InvalidArgument);
  const L lm(wg.graph, wg.weight, 2);
  CHECK_THROWS_WITH_AS(lm.potential(NodeId(42)),
                       "target node 42 is out of range: the graph has 9 nodes", InvalidArgument);
  CHECK_THROWS_AS(lm.lower_bound(NodeId::invalid(), NodeId(0)), InvalidArgument);
  ArcArray<double> negative(wg.graph.num_arcs(), 1.0);
  negative[ArcId(3)] = -1;
  CHECK_THROWS_AS((Landmarks<StaticDigraph, double>(wg.graph, negative, 2)), InvalidArgument);
}

}  // namespace test_landmarks
