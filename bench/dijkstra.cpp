// Single-pair shortest paths on splitmix grids (corner to corner) and on the NY road topology:
// dynroute's Dijkstra, bidirectional Dijkstra, reverse tree and A* with 16 landmarks (ALT, built
// before timing; its build is timed apart) beside a plain hand-written CSR Dijkstra and
// Boost.Graph's dijkstra_shortest_paths, in the same binary. Every peer's cost is
// checked against dynroute's before timing.
#include <benchmark/benchmark.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>

#include <stdexcept>

#include "support/instances.hpp"

namespace {

using namespace dynroute;
using dynroute::bench::grid;

std::int64_t ours(const WeightedGraph<std::uint32_t>& wg, NodeId s, NodeId t) {
  Dijkstra<StaticDigraph, std::int64_t> q(wg.graph);
  return q.shortest_path(wg.weight, s, t)->cost;
}

void check(benchmark::State& state, std::int64_t got, std::int64_t want) {
  if (got != want)
    state.SkipWithError(("cost " + std::to_string(got) + " != " + std::to_string(want)).c_str());
}

template <class Run>
void time_query(benchmark::State& state, std::int64_t want, Run&& run) {
  check(state, run(), want);
  for (auto _ : state) benchmark::DoNotOptimize(run());
}

void BM_Dijkstra(benchmark::State& state) {
  const auto& wg = grid(static_cast<std::size_t>(state.range(0)));
  const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
  Dijkstra<StaticDigraph, std::int64_t> q(wg.graph);
  time_query(state, ours(wg, s, t), [&] { return q.shortest_path(wg.weight, s, t)->cost; });
}

void BM_BidirectionalDijkstra(benchmark::State& state) {
  const auto& wg = grid(static_cast<std::size_t>(state.range(0)));
  const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
  BidirectionalDijkstra<StaticDigraph, std::int64_t> q(wg.graph);
  time_query(state, ours(wg, s, t), [&] { return q.shortest_path(wg.weight, s, t)->cost; });
}

void BM_ReverseTreeFull(benchmark::State& state) {
  const auto& wg = grid(static_cast<std::size_t>(state.range(0)));
  const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
  ReverseShortestPathTree<StaticDigraph, std::int64_t> q(wg.graph);
  time_query(state, ours(wg, s, t), [&] {
    q.build(wg.weight, t);
    return q.distance_to_target(s);
  });
}

constexpr std::size_t bench_landmarks = 16;

void BM_AStarLandmarks(benchmark::State& state) {
  const auto& wg = grid(static_cast<std::size_t>(state.range(0)));
  const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
  const Landmarks<StaticDigraph, std::int64_t> lm(wg.graph, wg.weight, bench_landmarks);
  AStar<StaticDigraph, std::int64_t> q(wg.graph);
  time_query(state, ours(wg, s, t),
             [&] { return q.shortest_path(wg.weight, lm.potential(t), s, t)->cost; });
  state.counters["touched"] = static_cast<double>(q.touched_count());
}

void BM_PlainCsrDijkstra(benchmark::State& state) {
  const auto& wg = grid(static_cast<std::size_t>(state.range(0)));
  const auto plain = dynroute::bench::to_plain(wg);
  const NodeId s(0), t(static_cast<std::uint32_t>(wg.graph.num_nodes() - 1));
  dynroute::bench::PlainDijkstra q(plain);
  time_query(state, ours(wg, s, t), [&] { return q.run(s.value(), t.value()); });
}

// Boost.Graph stops at the target through a visitor that throws (the documented way to exit early).
struct FoundTarget {};
struct StopAt : boost::default_dijkstra_visitor {
  std::uint32_t target;
  explicit StopAt(std::uint32_t t) : target(t) {}
  template <class V, class G>
  void finish_vertex(V v, const G&) const {
    if (v == target) throw FoundTarget{};
  }
};

void BM_BoostDijkstra(benchmark::State& state) {
  const auto& wg = grid(static_cast<std::size_t>(state.range(0)));
  using Graph =
      boost::compressed_sparse_row_graph<boost::directedS, boost::no_property,
                                         boost::property<boost::edge_weight_t, std::int64_t>>;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  std::vector<std::int64_t> weights;
  for (std::uint32_t a = 0; a < wg.graph.num_arcs(); ++a) {
    edges.emplace_back(wg.graph.tail(ArcId(a)).value(), wg.graph.head(ArcId(a)).value());
    weights.push_back(wg.weight[ArcId(a)]);
  }
  const Graph g(boost::edges_are_sorted, edges.begin(), edges.end(), weights.begin(),
                wg.graph.num_nodes());
  const std::uint32_t s = 0, t = static_cast<std::uint32_t>(wg.graph.num_nodes() - 1);
  std::vector<std::int64_t> dist(wg.graph.num_nodes());
  std::vector<Graph::vertex_descriptor> pred(wg.graph.num_nodes());
  const auto index = get(boost::vertex_index, g);
  auto run = [&] {
    try {
      boost::dijkstra_shortest_paths(
          g, s,
          boost::distance_map(boost::make_iterator_property_map(dist.begin(), index))
              .predecessor_map(boost::make_iterator_property_map(pred.begin(), index))
              .visitor(StopAt(t)));
    } catch (const FoundTarget&) {
    }
    return dist[t];
  };
  time_query(state, ours(wg, NodeId(s), NodeId(t)), run);
}

void BM_NewYork(benchmark::State& state, int which) {
  const io::TextGraph* ny = dynroute::bench::new_york();
  if (ny == nullptr) {
    state.SkipWithError("NY topology not found under ../shared");
    return;
  }
  const auto& wg = ny->weighted;
  const NodeId s(1 - ny->first_id), t(84336 - ny->first_id);
  if (which == 0) {
    Dijkstra<StaticDigraph, std::int64_t> q(wg.graph);
    time_query(state, 294715, [&] { return q.shortest_path(wg.weight, s, t)->cost; });
  } else if (which == 1) {
    BidirectionalDijkstra<StaticDigraph, std::int64_t> q(wg.graph);
    time_query(state, 294715, [&] { return q.shortest_path(wg.weight, s, t)->cost; });
  } else if (which == 3) {
    const Landmarks<StaticDigraph, std::int64_t> lm(wg.graph, wg.weight, bench_landmarks);
    AStar<StaticDigraph, std::int64_t> q(wg.graph);
    time_query(state, 294715,
               [&] { return q.shortest_path(wg.weight, lm.potential(t), s, t)->cost; });
    state.counters["touched"] = static_cast<double>(q.touched_count());
  } else if (which == 4) {  // the landmarks' build: 2 x 16 + 1 full searches
    for (auto _ : state) {
      const Landmarks<StaticDigraph, std::int64_t> lm(wg.graph, wg.weight, bench_landmarks);
      benchmark::DoNotOptimize(lm.count());
    }
  } else {
    const auto plain = dynroute::bench::to_plain(wg);
    dynroute::bench::PlainDijkstra q(plain);
    time_query(state, 294715, [&] { return q.run(s.value(), t.value()); });
  }
}

}  // namespace

#define GRID_SWEEP DenseRange(50, 300, 50)->Unit(benchmark::kMillisecond)
BENCHMARK(BM_Dijkstra)->GRID_SWEEP;
BENCHMARK(BM_PlainCsrDijkstra)->GRID_SWEEP;
BENCHMARK(BM_BoostDijkstra)->GRID_SWEEP;
BENCHMARK(BM_BidirectionalDijkstra)->GRID_SWEEP;
BENCHMARK(BM_ReverseTreeFull)->GRID_SWEEP;
BENCHMARK(BM_AStarLandmarks)->GRID_SWEEP;
BENCHMARK_CAPTURE(BM_NewYork, dijkstra, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NewYork, bidirectional, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NewYork, astar_landmarks, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NewYork, landmarks_build, 4)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_NewYork, plain_csr_dijkstra, 2)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
