// TimeDependentDijkstra against a brute-force oracle (every loopless path, its arrival worked out
// arc by arc) on many small random multigraphs with fixed seeds, under FIFO signal-like durations
// (exact) and under durations that are not FIFO (a real path, never earlier than the best).
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "dynroute/dynroute.hpp"
#include "support/random_graphs.hpp"

namespace test_time_dependent {

using namespace dynroute;

namespace {

constexpr double never = std::numeric_limits<double>::infinity();

// Each arc: a base time, then a signal at its end with a cycle, a green share and an offset; a
// vehicle entering at x leaves at the next green after x + base. FIFO by construction.
struct SignalDurations {
  std::vector<double> base, cycle, green, offset;
  double operator()(ArcId a, double x) const {
    const std::size_t i = a.index();
    const double at = x + base[i];
    if (cycle[i] == 0) return base[i];
    const double phase = std::fmod(at + offset[i], cycle[i]);
    const double wait = phase < green[i] ? 0.0 : cycle[i] - phase;
    return base[i] + wait;
  }
};

// Not FIFO: an arc is fast only in a window (entering just before it ends beats entering earlier).
struct WindowDurations {
  std::vector<double> slow, fast, opens, closes;
  double operator()(ArcId a, double x) const {
    const std::size_t i = a.index();
    return x >= opens[i] && x < closes[i] ? fast[i] : slow[i];
  }
};

SignalDurations random_signals(std::mt19937_64& rng, const StaticDigraph& g) {
  std::uniform_int_distribution<int> base(0, 9), cycle(0, 4), share(1, 9), offset(0, 59);
  SignalDurations d;
  for (std::size_t a = 0; a < g.num_arcs(); ++a) {
    const int c = cycle(rng);
    d.base.push_back(base(rng));
    d.cycle.push_back(c == 0 ? 0.0 : 15.0 * c);  // a quarter of the arcs have no signal
    d.green.push_back(d.cycle.back() * share(rng) / 10.0);
    d.offset.push_back(offset(rng));
  }
  return d;
}

WindowDurations random_windows(std::mt19937_64& rng, const StaticDigraph& g) {
  std::uniform_int_distribution<int> slow(5, 30), fast(0, 5), opens(0, 40), length(1, 20);
  WindowDurations d;
  for (std::size_t a = 0; a < g.num_arcs(); ++a) {
    d.slow.push_back(slow(rng));
    d.fast.push_back(fast(rng));
    d.opens.push_back(opens(rng));
    d.closes.push_back(d.opens.back() + length(rng));
  }
  return d;
}

// The arrival of a path's arcs applied in turn from `depart`.
template <class D>
double arrival_along(const std::vector<ArcId>& arcs, const D& duration, double depart) {
  double clock = depart;
  for (ArcId a : arcs) clock += duration(a, clock);
  return clock;
}

// The earliest arrival at t over every loopless s-t path the filters allow (infinite: none).
template <class D, class AF, class NF>
double best_loopless(const StaticDigraph& g, const D& duration, NodeId s, NodeId t, double depart,
                     const AF& arc_ok, const NF& node_ok) {
  std::vector<bool> on_path(g.num_nodes(), false);
  double best = never;
  std::function<void(NodeId, double)> walk = [&](NodeId u, double clock) {
    if (u == t) {
      best = std::min(best, clock);
      return;
    }
    on_path[u.index()] = true;
    for (ArcId a : g.out_arcs(u)) {
      const NodeId v = g.head(a);
      if (!arc_ok(a) || !node_ok(v) || on_path[v.index()]) continue;
      walk(v, clock + duration(a, clock));
    }
    on_path[u.index()] = false;
  };
  walk(s, depart);
  return best;
}

// The returned path chains from s to t through allowed arcs and nodes, and arrives when it says.
template <class D, class AF, class NF>
void check_path(const StaticDigraph& g, const D& duration, const Path<double>& p, NodeId s,
                NodeId t, double depart, double arrival, const AF& arc_ok, const NF& node_ok) {
  REQUIRE(p.nodes.size() == p.arcs.size() + 1);
  CHECK(p.nodes.front() == s);
  CHECK(p.nodes.back() == t);
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    CHECK(g.tail(p.arcs[i]) == p.nodes[i]);
    CHECK(g.head(p.arcs[i]) == p.nodes[i + 1]);
    CHECK(arc_ok(p.arcs[i]));
    CHECK(node_ok(p.nodes[i + 1]));
  }
  CHECK(arrival_along(p.arcs, duration, depart) == doctest::Approx(arrival));
  CHECK(p.cost == doctest::Approx(arrival - depart));
}

struct Filters {
  std::vector<bool> arc_ok, node_ok;
  bool arc(ArcId a) const { return arc_ok[a.index()]; }
  bool node(NodeId v) const { return node_ok[v.index()]; }
};

Filters random_filters(std::mt19937_64& rng, const StaticDigraph& g) {
  std::bernoulli_distribution drop(0.15);
  Filters f;
  for (std::size_t a = 0; a < g.num_arcs(); ++a) f.arc_ok.push_back(!drop(rng));
  for (std::size_t v = 0; v < g.num_nodes(); ++v) f.node_ok.push_back(!drop(rng));
  return f;
}

// All-pairs distances over the signals' base times (a lower bound on every duration), by
// Floyd-Warshall.
std::vector<std::vector<double>> base_distances(const StaticDigraph& g, const SignalDurations& d) {
  const std::size_t n = g.num_nodes();
  std::vector<std::vector<double>> dist(n, std::vector<double>(n, never));
  for (std::size_t v = 0; v < n; ++v) dist[v][v] = 0;
  for (std::size_t a = 0; a < g.num_arcs(); ++a) {
    const ArcId arc(static_cast<std::uint32_t>(a));
    double& uv = dist[g.tail(arc).index()][g.head(arc).index()];
    uv = std::min(uv, d.base[a]);
  }
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j)
        dist[i][j] = std::min(dist[i][j], dist[i][k] + dist[k][j]);
    }
  }
  return dist;
}

}  // namespace

TEST_CASE("time-dependent Dijkstra: FIFO signals, the earliest arrival of every loopless path") {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> departure(0.0, 120.0);
  int reachable = 0, unreachable = 0, waited = 0;
  for (int round = 0; round < 800; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const SignalDurations duration = random_signals(rng, g);
    const Filters f = random_filters(rng, g);
    const auto arc_ok = [&](ArcId a) { return f.arc(a); };
    const auto node_ok = [&](NodeId v) { return f.node(v); };
    TimeDependentDijkstra<StaticDigraph> q(g);  // reused across every pair of the graph
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const double depart = departure(rng);
        const double want =
            best_loopless(g, duration, NodeId(s), NodeId(t), depart, arc_ok, node_ok);
        const bool found = q.run(duration, NodeId(s), NodeId(t), depart, arc_ok, node_ok);
        REQUIRE(found == std::isfinite(want));
        if (!found) {
          CHECK(q.arrival() == never);
          ++unreachable;
          continue;
        }
        ++reachable;
        CHECK(q.arrival() == doctest::Approx(want));
        const Path<double> p = q.path();
        check_path(g, duration, p, NodeId(s), NodeId(t), depart, q.arrival(), arc_ok, node_ok);
        double free = depart;
        for (ArcId a : p.arcs) free += duration.base[a.index()];
        waited += q.arrival() > free + 1e-9;
      }
    }
  }
  // The rounds cover both outcomes and paths that wait at a red.
  CHECK(reachable > 5000);
  CHECK(unreachable > 1000);
  CHECK(waited > 1000);
}

TEST_CASE("time-dependent Dijkstra with a bound: the same arrivals, fewer nodes") {
  std::mt19937_64 rng(314);
  std::uniform_real_distribution<double> departure(0.0, 120.0), switch_on(0.0, 150.0),
      share(0.0, 1.0);
  std::size_t plain_nodes = 0, bounded_nodes = 0, switched_nodes = 0, inconsistent = 0;
  for (int round = 0; round < 800; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const SignalDurations duration = random_signals(rng, g);
    const auto lower = base_distances(g, duration);
    TimeDependentDijkstra<StaticDigraph> plain(g), bounded(g), switched(g), reopening(g);
    std::vector<double> factor;
    for (std::size_t v = 0; v < g.num_nodes(); ++v) factor.push_back(share(rng));
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const double depart = departure(rng);
        // Consistent: the base-time distance. Admissible but not consistent: 0 until a time,
        // the base-time distance after it (a bound that is exact only late in the horizon).
        const auto always = [&](NodeId v, double) { return lower[v.index()][t]; };
        const double from = depart + switch_on(rng);
        const auto late = [&](NodeId v, double x) { return x > from ? lower[v.index()][t] : 0.0; };
        // Admissible and, node to node, inconsistent: labels improve after their node was taken.
        const auto shaky = [&](NodeId v, double) {
          return factor[v.index()] * lower[v.index()][t];
        };
        for (std::size_t a = 0; a < g.num_arcs(); ++a) {
          const ArcId arc(static_cast<std::uint32_t>(a));
          inconsistent += shaky(g.tail(arc), 0) > duration.base[a] + shaky(g.head(arc), 0) + 1e-9;
        }
        const bool found = plain.run(duration, NodeId(s), NodeId(t), depart);
        REQUIRE(bounded.run(duration, NodeId(s), NodeId(t), depart, AllowAll{}, AllowAll{},
                            always) == found);
        REQUIRE(switched.run(duration, NodeId(s), NodeId(t), depart, AllowAll{}, AllowAll{},
                             late) == found);
        REQUIRE(reopening.run(duration, NodeId(s), NodeId(t), depart, AllowAll{}, AllowAll{},
                              shaky) == found);
        plain_nodes += plain.touched_nodes().size();
        bounded_nodes += bounded.touched_nodes().size();
        switched_nodes += switched.touched_nodes().size();
        if (!found) continue;
        CHECK(bounded.arrival() == doctest::Approx(plain.arrival()));
        CHECK(switched.arrival() == doctest::Approx(plain.arrival()));
        CHECK(reopening.arrival() == doctest::Approx(plain.arrival()));
        check_path(g, duration, bounded.path(), NodeId(s), NodeId(t), depart, bounded.arrival(),
                   AllowAll{}, AllowAll{});
        check_path(g, duration, switched.path(), NodeId(s), NodeId(t), depart, switched.arrival(),
                   AllowAll{}, AllowAll{});
      }
    }
  }
  CHECK(bounded_nodes < plain_nodes);
  CHECK(switched_nodes < plain_nodes);
  CHECK(inconsistent > 1000);  // the shaky bound does make nodes be taken again somewhere
}

TEST_CASE("time-dependent Dijkstra without FIFO: a real path, never earlier than the best") {
  std::mt19937_64 rng(77);
  int later = 0, pairs = 0;
  for (int round = 0; round < 600; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const WindowDurations duration = random_windows(rng, g);
    TimeDependentDijkstra<StaticDigraph> q(g);
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const double want =
            best_loopless(g, duration, NodeId(s), NodeId(t), 0.0, AllowAll{}, AllowAll{});
        const bool found = q.run(duration, NodeId(s), NodeId(t), 0.0);
        REQUIRE(found == std::isfinite(want));
        if (!found) continue;
        ++pairs;
        CHECK(q.arrival() >= want - 1e-9);
        later += q.arrival() > want + 1e-9;
        check_path(g, duration, q.path(), NodeId(s), NodeId(t), 0.0, q.arrival(), AllowAll{},
                   AllowAll{});
      }
    }
  }
  CHECK(pairs > 3000);
  CHECK(later > 0);  // the windows do break FIFO somewhere, so this case tests what it says
}

TEST_CASE("time-dependent Dijkstra: constant durations give Dijkstra's distances") {
  std::mt19937_64 rng(5);
  for (int round = 0; round < 300; ++round) {
    const auto wg = dynroute::testing::random_graph(rng);
    const StaticDigraph& g = wg.graph;
    const auto constant = [&](ArcId a, double) { return static_cast<double>(wg.weight[a]); };
    TimeDependentDijkstra<StaticDigraph> td(g);
    Dijkstra<StaticDigraph, std::int64_t> dij(g);
    for (std::uint32_t s = 0; s < g.num_nodes(); ++s) {
      for (std::uint32_t t = 0; t < g.num_nodes(); ++t) {
        const bool found = td.run(constant, NodeId(s), NodeId(t), 1000.0);
        REQUIRE(found == dij.run(wg.weight, NodeId(s), NodeId(t)));
        if (found) CHECK(td.arrival() - 1000.0 == static_cast<double>(dij.target_cost()));
      }
    }
  }
}

TEST_CASE("time-dependent Dijkstra: an arc timed +infinity is closed at that time only") {
  // 0 -> 1 -> 3 is short but arc 1 -> 3 is closed before t = 50; 0 -> 2 -> 3 is long.
  const std::vector<ArcEnds> arcs = {{NodeId(0), NodeId(1)},
                                     {NodeId(1), NodeId(3)},
                                     {NodeId(0), NodeId(2)},
                                     {NodeId(2), NodeId(3)}};
  const std::vector<double> unused(arcs.size(), 0.0);
  const auto g = make_weighted_graph<double>(4, arcs, unused).graph;
  const auto duration = [&g](ArcId a, double x) {
    const bool short_way = g.tail(a) == NodeId(1) || g.head(a) == NodeId(1);
    if (g.tail(a) == NodeId(1) && x < 50) return never;
    return short_way ? 5.0 : 30.0;
  };
  TimeDependentDijkstra<StaticDigraph> q(g);
  REQUIRE(q.run(duration, NodeId(0), NodeId(3), 0.0));
  CHECK(q.arrival() == 60.0);
  CHECK(q.path().nodes == std::vector<NodeId>{NodeId(0), NodeId(2), NodeId(3)});
  REQUIRE(q.run(duration, NodeId(0), NodeId(3), 46.0));
  CHECK(q.arrival() == 56.0);
  CHECK(q.path().nodes == std::vector<NodeId>{NodeId(0), NodeId(1), NodeId(3)});
  const auto closed = [](ArcId, double) { return never; };
  CHECK_FALSE(q.run(closed, NodeId(0), NodeId(3), 0.0));
  CHECK_THROWS_WITH_AS(q.path(), "the last search reached no target", InvalidArgument);
  // The one-call form: the path and its travel time, or nothing.
  const auto late = q.earliest_path(duration, NodeId(0), NodeId(3), 46.0);
  REQUIRE(late.has_value());
  CHECK(late->nodes == std::vector<NodeId>{NodeId(0), NodeId(1), NodeId(3)});
  CHECK(late->cost == 10.0);
  CHECK_FALSE(q.earliest_path(closed, NodeId(0), NodeId(3), 0.0).has_value());
}

TEST_CASE("time-dependent Dijkstra: bad input throws, naming the value") {
  const auto wg = io::make_grid(3, 3);
  TimeDependentDijkstra<StaticDigraph> q(wg.graph);
  const auto one = [](ArcId, double) { return 1.0; };
  CHECK_THROWS_WITH_AS(q.run(one, NodeId(9), NodeId(0), 0.0),
                       "source node 9 is out of range: the graph has 9 nodes", InvalidArgument);
  CHECK_THROWS_WITH_AS(q.run(one, NodeId(0), NodeId(42), 0.0),
                       "target node 42 is out of range: the graph has 9 nodes", InvalidArgument);
  CHECK_THROWS_WITH_AS(q.run(one, NodeId(0), NodeId(8), NAN), "departure time NaN is not finite",
                       InvalidArgument);
  const auto negative = [](ArcId, double x) { return x > 1.5 ? -2.0 : 1.0; };
  CHECK_THROWS_WITH_AS(
      q.run(negative, NodeId(0), NodeId(8), 0.0),
      doctest::Contains("entered at 2.000000 has duration -2.000000; durations must be >= 0"),
      InvalidArgument);
  const auto nan = [](ArcId, double) { return NAN; };
  CHECK_THROWS_WITH_AS(q.run(nan, NodeId(0), NodeId(8), 0.0), doctest::Contains("has duration NaN"),
                       InvalidArgument);
  // The query stays usable after a throw.
  REQUIRE(q.run(one, NodeId(0), NodeId(8), 0.0));
  CHECK(q.arrival() == 4.0);
}

}  // namespace test_time_dependent
