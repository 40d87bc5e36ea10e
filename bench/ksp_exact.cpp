// dynroute's exact k shortest simple paths on every instance of support/ksp_instances.hpp, two
// ways, beside one s-t Dijkstra (dijkstra/, a reused query object) on the same instance in the
// same binary, for the ratio of the two: exact/ reuses one KShortestPathsQuery (its arrays
// allocated once, as a navigator or any repeated caller holds it; the first query is run before the
// clock), exact_fresh/ calls the one-off k_shortest_paths(), which makes a query object per call.
// The label holds the cost list, for the cross-check of run_ksp_comparison.py; exact/ also counts
// the nodes each part of one query touched. Median of 5 repetitions.
#include <benchmark/benchmark.h>

#include <type_traits>

#include "support/ksp_instances.hpp"

namespace {

template <class Dist>
void set_cost_label(benchmark::State& state, const dynroute::KShortestPathsView<Dist>& paths) {
  std::vector<Dist> costs;
  for (std::size_t i = 0; i < paths.size(); ++i) costs.push_back(paths.cost(i));
  state.SetLabel(dynroute::bench::cost_label(costs));
}

void exact(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t k) {
        using Dist = dynroute::distance_for_t<std::remove_cvref_t<decltype(w)>>;
        dynroute::KShortestPathsQuery<dynroute::StaticDigraph, Dist> query(g);
        query.run(w, s, t, k);  // the arrays grow to this query's size once
        for (auto _ : state) benchmark::DoNotOptimize(query.run(w, s, t, k).cost(0));
        set_cost_label(state, query.run(w, s, t, k));
        // The work of one query: nodes the forward search labelled, the guided tree settled, the
        // resolving searches labelled.
        const dynroute::KShortestPathsStats& work = query.stats();
        state.counters["forward_nodes"] = static_cast<double>(work.forward_nodes);
        state.counters["tree_nodes"] = static_cast<double>(work.tree_nodes);
        state.counters["search_nodes"] = static_cast<double>(work.search_nodes);
      });
}

void exact_fresh(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t k) {
        for (auto _ : state) {
          auto r = dynroute::k_shortest_paths(g, w, s, t, k);
          benchmark::DoNotOptimize(r.costs.data());
        }
        state.SetLabel(
            dynroute::bench::cost_label(dynroute::k_shortest_paths(g, w, s, t, k).costs));
      });
}

void one_dijkstra(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t) {
        using Dist = dynroute::distance_for_t<std::remove_cvref_t<decltype(w)>>;
        dynroute::Dijkstra<dynroute::StaticDigraph, Dist> search(g);
        search.run(w, s, t);
        for (auto _ : state) {
          search.run(w, s, t);
          benchmark::DoNotOptimize(search.target_cost());
        }
        state.SetLabel(dynroute::bench::cost_label(std::vector<Dist>{search.target_cost()}));
      });
}

}  // namespace

int main(int argc, char** argv) {
  dynroute::bench::register_per_instance("dijkstra", one_dijkstra, dynroute::bench::Runs::repeated);
  dynroute::bench::register_per_instance("exact", exact, dynroute::bench::Runs::repeated);
  dynroute::bench::register_per_instance("exact_fresh", exact_fresh,
                                         dynroute::bench::Runs::repeated);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
