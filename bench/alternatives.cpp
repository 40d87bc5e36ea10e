// Alternatives with limited overlap (theta = 0.5, k = 3) by each method on the instances of up to
// 300,000 nodes (grids, NY, the SUMO nets; not the k sweep), median of 5 repetitions (exact_filter:
// one run, with at most 20,000 paths examined). The label: costs, then the largest pairwise
// similarity.
#include <benchmark/benchmark.h>

#include <sstream>

#include "support/ksp_instances.hpp"

namespace {

template <dynroute::AlternativesMethod M>
void alternatives_run(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t) {
        dynroute::AlternativesOptions o;
        o.method = M;
        o.k = 3;
        o.theta = 0.5;
        o.max_examined = 20000;
        std::ostringstream label;
        for (auto _ : state) {
          const auto r = dynroute::alternatives(g, w, s, t, o);
          label.str("");
          double worst = 0;
          for (std::size_t i = 0; i < r.paths.size(); ++i) {
            for (std::size_t j = 0; j < r.paths.size(); ++j) {
              if (i != j) worst = std::max(worst, r.similarity[i][j]);
            }
          }
          label << dynroute::bench::cost_label(r.costs) << " max_sim=" << worst
                << (r.budget_exhausted ? " budget_exhausted" : "");
          state.counters["paths"] = static_cast<double>(r.paths.size());
        }
        state.SetLabel(label.str());
      });
}

}  // namespace

int main(int argc, char** argv) {
  using dynroute::AlternativesMethod;
  // Up to 300,000 nodes, and k does not matter here (the k sweep is skipped).
  auto small = [](const dynroute::bench::KspInstance& i) {
    return i.size <= 300000 && i.name.find("_k") == std::string::npos;
  };
  dynroute::bench::register_per_instance("esx", alternatives_run<AlternativesMethod::esx>,
                                         dynroute::bench::Runs::repeated, small);
  dynroute::bench::register_per_instance("penalty", alternatives_run<AlternativesMethod::penalty>,
                                         dynroute::bench::Runs::repeated, small);
  dynroute::bench::register_per_instance("exact_filter",
                                         alternatives_run<AlternativesMethod::exact_filter>,
                                         dynroute::bench::Runs::capped, small);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
