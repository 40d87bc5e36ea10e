// One full decision on Ingolstadt21 (the paper's request OD): k = 3 candidates already generated;
// timed: their features (Markov prediction along each route, arrival-time aware), the posterior,
// and the policy with its rationale. Also one Markov update of every edge of the network, and one
// travel-time model update of every edge. Needs ../shared (skipped with a message without it).
#include <benchmark/benchmark.h>

#include <random>

#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/road/edge_attributes.hpp"
#include "support/ksp_instances.hpp"

namespace {

using namespace dynroute;

struct Setup {
  const bench::SumoInstance* inst = nullptr;
  std::unique_ptr<traffic::TravelTimeModel> model;
  std::unique_ptr<traffic::MarkovEdgeStates> markov;
  std::vector<std::vector<NodeId>> routes;
  std::vector<traffic::EdgeObservation> observations;  // one interval's worth, every edge
};

const Setup* setup() {
  static std::unique_ptr<Setup> s = [] {
    auto out = std::make_unique<Setup>();
    out->inst = bench::sumo_instance("ingolstadt21");
    if (out->inst == nullptr) return std::unique_ptr<Setup>();
    const auto& tg = out->inst->tg;
    out->model = std::make_unique<traffic::TravelTimeModel>(out->inst->net, tg);
    const std::vector<double> free = road::edge_free_flow_times(out->inst->net, tg);
    traffic::MarkovOptions o;
    o.interval = 30.0;
    out->markov = std::make_unique<traffic::MarkovEdgeStates>(
        free, road::edge_classes(out->inst->net, tg), o);
    // Ten minutes of synthetic congestion so every edge has counts and state moments.
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> ratio(0.05, 1.0);
    for (int step = 0; step < 600; ++step) {
      for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
        out->markov->observe(NodeId(v), {-1, -1, free[v] / ratio(rng), 1});
      }
    }
    for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
      out->observations.push_back({-1, -1, 2 * free[v], 1});
    }
    const auto alt = alternatives(tg.graph, out->inst->time, out->inst->s, out->inst->t,
                                  AlternativesOptions{AlternativesMethod::esx, 3, 0.5});
    for (const auto& p : alt.paths) out->routes.push_back(p.nodes);
    return out;
  }();
  return s.get();
}

void BM_Decision(benchmark::State& state) {
  const Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("Ingolstadt21 not found under ../shared");
    return;
  }
  const auto& net = s->inst->net;
  const auto& tg = s->inst->tg;
  decision::Preferences prefs;
  decision::BayesianPolicy policy;
  std::size_t chosen = 0;
  for (auto _ : state) {
    decision::DecisionContext ctx;
    ctx.vehicle = "veh_1";
    ctx.current_edge = "-30482615#4";
    ctx.target_edge = "-315358244";
    ctx.next_junction = {"j", "traffic_light", true};
    for (const auto& r : s->routes) {
      ctx.candidates.push_back(
          decision::make_candidate(net, tg, *s->model, s->markov.get(), r, prefs));
    }
    const decision::Decision d = policy.decide(ctx);
    chosen = d.chosen;
    benchmark::DoNotOptimize(d.rationale.text.data());
  }
  state.counters["candidates"] = static_cast<double>(s->routes.size());
  state.counters["route_edges"] = static_cast<double>(s->routes.empty() ? 0 : s->routes[0].size());
  state.SetLabel("chosen path" + std::to_string(chosen + 1));
}

void BM_MarkovUpdateAllEdges(benchmark::State& state) {
  const Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("Ingolstadt21 not found under ../shared");
    return;
  }
  traffic::MarkovEdgeStates markov = *s->markov;
  for (auto _ : state) {
    for (std::uint32_t v = 0; v < s->observations.size(); ++v)
      markov.observe(NodeId(v), s->observations[v]);
    benchmark::ClobberMemory();
  }
  state.counters["edges"] = static_cast<double>(s->observations.size());
}

void BM_TravelTimeUpdateAllEdges(benchmark::State& state) {
  const Setup* s = setup();
  if (s == nullptr) {
    state.SkipWithError("Ingolstadt21 not found under ../shared");
    return;
  }
  traffic::TravelTimeModel model = *s->model;
  for (auto _ : state) {
    for (std::uint32_t v = 0; v < s->observations.size(); ++v) {
      model.observe(NodeId(v), s->observations[v]);
    }
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_Decision)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_MarkovUpdateAllEdges)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_TravelTimeUpdateAllEdges)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
