// dynroute's exact k shortest simple paths (KShortestPathsGenerator) on every instance of
// support/ksp_instances.hpp. The label holds the cost list, for the cross-check of
// run_ksp_comparison.py. Median of 5 repetitions; each repetition builds the generator afresh
// (reverse tree included).
#include <benchmark/benchmark.h>

#include "support/ksp_instances.hpp"

namespace {

void exact(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t k) {
        std::vector<decltype(dynroute::k_shortest_paths(g, w, s, t, 1).costs)> last(1);
        for (auto _ : state) {
          auto r = dynroute::k_shortest_paths(g, w, s, t, k);
          benchmark::DoNotOptimize(r.costs.data());
          last[0] = std::move(r.costs);
        }
        state.SetLabel(dynroute::bench::cost_label(last[0]));
      });
}

}  // namespace

int main(int argc, char** argv) {
  dynroute::bench::register_per_instance("exact", exact, dynroute::bench::Runs::repeated);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
