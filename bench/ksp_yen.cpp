// Textbook Yen (yen_k_shortest_paths, Dijkstra spur searches) on every instance, one run each
// under a time cap (DYNROUTE_BENCH_CAP_S, default 10 s): a run past the cap is reported as an error
// "> cap" and has no cost list.
#include <benchmark/benchmark.h>

#include <chrono>

#include "dynroute/ksp/yen.hpp"
#include "support/ksp_instances.hpp"

namespace {

void yen(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t k) {
        const double cap = dynroute::bench::peer_cap_seconds();
        for (auto _ : state) {
          const auto deadline = std::chrono::steady_clock::now() +
                                std::chrono::milliseconds(static_cast<std::int64_t>(cap * 1000));
          const auto r = dynroute::yen_k_shortest_paths(g, w, s, t, k, deadline);
          if (r.timed_out) {
            state.SkipWithError(("> cap " + std::to_string(static_cast<int>(cap)) + " s").c_str());
            break;
          }
          state.SetLabel(dynroute::bench::cost_label(r.costs));
        }
      });
}

}  // namespace

int main(int argc, char** argv) {
  dynroute::bench::register_per_instance("yen", yen, dynroute::bench::Runs::capped);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
