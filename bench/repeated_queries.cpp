// Repeated queries on one loaded graph, as a navigator makes them: the same 1,000 random reachable
// OD pairs (random_reachable_pairs, seed 7: the pairs of dynroute-ksp --repeat 1000
// --random-pairs 7) for every query type, query objects reused. Reported per query: median_us and
// p95_us (over all repetitions), beside the time of one pass over the pairs.
//   instances: Ingolstadt21 and Cologne3 turn graphs (free-flow times), the 300 x 300 grid
//   query types: a plain hand-written CSR Dijkstra (support/plain_dijkstra.hpp), dynroute's
//   Dijkstra query object (run, then the target's distance), k shortest paths k = 1 (one forward
//   search) and k = 3, alternatives k = 3 with ESX and with the penalty method (theta 0.5)
// Every query type's first cost is checked against the plain Dijkstra's on every pair.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "dynroute/search/random_pairs.hpp"
#include "support/ksp_instances.hpp"

namespace {

using namespace dynroute;
using Clock = std::chrono::steady_clock;

constexpr std::size_t num_pairs = 1000;
constexpr std::uint64_t pair_seed = 7;

// Times every query of each pass; sets median_us and p95_us (nearest rank) over all of them.
template <class Query>
void time_queries(benchmark::State& state, const std::vector<std::pair<NodeId, NodeId>>& pairs,
                  Query&& query) {
  std::vector<double> us;
  for (auto _ : state) {
    for (const auto& [s, t] : pairs) {
      const auto t0 = Clock::now();
      benchmark::DoNotOptimize(query(s, t));
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
  }
  std::sort(us.begin(), us.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size())));
    return us[std::min(us.size() - 1, i == 0 ? 0 : i - 1)];
  };
  state.counters["median_us"] = rank(0.5);
  state.counters["p95_us"] = rank(0.95);
  state.counters["queries"] = static_cast<double>(us.size());
}

// The query types on one graph and metric; `check` compares each type's cost with the plain one.
template <class W>
void register_queries(const std::string& instance,
                      std::function<std::pair<const StaticDigraph*, const ArcArray<W>*>()> load,
                      int repetitions) {
  using Dist = distance_for_t<ArcArray<W>>;
  struct Loaded {
    const StaticDigraph* g = nullptr;
    const ArcArray<W>* w = nullptr;
    std::vector<std::pair<NodeId, NodeId>> pairs;
    std::vector<Dist> want;
  };
  auto loaded = std::make_shared<Loaded>();
  auto ready = [loaded, load](benchmark::State& state) {
    if (loaded->g == nullptr) {
      std::tie(loaded->g, loaded->w) = load();
      if (loaded->g == nullptr) {
        state.SkipWithError("instance data not found under ../shared");
        return false;
      }
      loaded->pairs = random_reachable_pairs(*loaded->g, *loaded->w, num_pairs, pair_seed);
      Dijkstra<StaticDigraph, Dist> d(*loaded->g);
      for (const auto& [s, t] : loaded->pairs) {
        d.run(*loaded->w, s, t);
        loaded->want.push_back(d.target_cost());
      }
    }
    return true;
  };
  auto check = [loaded](benchmark::State& state, auto&& cost_of) {
    for (std::size_t i = 0; i < loaded->pairs.size(); ++i) {
      const Dist got = cost_of(loaded->pairs[i].first, loaded->pairs[i].second);
      if (std::abs(static_cast<double>(got - loaded->want[i])) > 1e-6 * std::abs(loaded->want[i])) {
        state.SkipWithError(("cost mismatch on pair " + std::to_string(i)).c_str());
        return false;
      }
    }
    return true;
  };
  auto add = [&](const std::string& kind, auto body) {
    benchmark::RegisterBenchmark((kind + "/" + instance).c_str(),
                                 [ready, body](benchmark::State& state) {
                                   if (ready(state)) body(state);
                                 })
        ->Iterations(repetitions)
        ->Unit(benchmark::kMillisecond);
  };
  add("plain_csr_dijkstra", [loaded, check](benchmark::State& state) {
    const auto plain = dynroute::bench::to_plain(*loaded->g, *loaded->w);
    dynroute::bench::PlainDijkstra<W, Dist> q(plain);
    auto run = [&](NodeId s, NodeId t) { return q.run(s.value(), t.value()); };
    if (check(state, run)) time_queries(state, loaded->pairs, run);
  });
  add("dijkstra", [loaded, check](benchmark::State& state) {
    Dijkstra<StaticDigraph, Dist> q(*loaded->g);
    auto run = [&](NodeId s, NodeId t) {
      q.run(*loaded->w, s, t);
      return q.target_cost();
    };
    if (check(state, run)) time_queries(state, loaded->pairs, run);
  });
  for (std::size_t k : {1, 3}) {
    add("ksp_exact_k" + std::to_string(k), [loaded, check, k](benchmark::State& state) {
      KShortestPathsQuery<StaticDigraph, Dist> q(*loaded->g);
      auto run = [&](NodeId s, NodeId t) { return q.run(*loaded->w, s, t, k).cost(0); };
      if (check(state, run)) time_queries(state, loaded->pairs, run);
    });
  }
  for (auto method : {AlternativesMethod::esx, AlternativesMethod::penalty}) {
    add(std::string("alternatives_") + to_string(method) + "_k3", [loaded, check, method](
                                                                      benchmark::State& state) {
      AlternativesQuery<StaticDigraph, Dist> q(*loaded->g);
      AlternativesOptions o;
      o.method = method;
      o.k = 3;
      o.theta = 0.5;
      auto run = [&](NodeId s, NodeId t) { return q.run(*loaded->w, *loaded->w, s, t, o).cost(0); };
      if (check(state, run)) time_queries(state, loaded->pairs, run);
    });
  }
}

void register_all() {
  for (const char* net : {"ingolstadt21", "cologne3"}) {
    register_queries<double>(
        std::string("sumo_") + net,
        [net]() -> std::pair<const StaticDigraph*, const ArcArray<double>*> {
          const auto* inst = dynroute::bench::sumo_instance(net);
          if (inst == nullptr) return {nullptr, nullptr};
          return {&inst->tg.graph, &inst->time};
        },
        5);
  }
  register_queries<std::uint32_t>(
      "grid_300",
      []() -> std::pair<const StaticDigraph*, const ArcArray<std::uint32_t>*> {
        const auto& wg = dynroute::bench::grid(300);
        return {&wg.graph, &wg.weight};
      },
      1);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
