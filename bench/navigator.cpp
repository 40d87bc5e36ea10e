// The navigator's decision point end to end on Ingolstadt21's turn graph: a vehicle near the end
// of its edge gets k = 3 alternatives (ESX) to its destination, their features and Markov
// predictions (64 draws each), the posterior, the Bayesian policy's choice and rationale, and the
// spliced route set in the simulator. BM_DecisionPoint times one vehicle per update() (with the
// default horizon of 300 s and without one; p50_us and p95_us are over the single updates that
// decided; nodes_p50 and nodes_p95 count the nodes their alternatives searches touched);
// BM_DecisionPointCity the same on Bad Hersfeld (4,057 car edges);
// BM_DecisionBatch 100 vehicles due in the same update(), with and without coordination, on 1 and
// 2 threads. The simulator is staged: each iteration moves every vehicle to the next edge of its
// route, 30 m before the edge's end; a vehicle at the end of its route arrives and a new one
// departs on the next of 1,000 random OD pairs (fixed seed), so the free-flow plan at departure is
// part of the cost; ten minutes of synthetic observations are behind the Markov model. The
// default horizon (300 s) applies. Vehicles move here while the clock stands still, so the
// navigator reads every position and decides again where nothing changed (max_speed_factor 0,
// redecide_unchanged): what is timed is the decision, not how often one is due. Junctions with
// one way on are still passed undecided. Needs ../shared (skipped without it).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/navigate/navigator.hpp"
#include "dynroute/road/edge_attributes.hpp"
#include "dynroute/search/random_pairs.hpp"
#include "support/ksp_instances.hpp"

namespace {

using namespace dynroute;

// A TrafficSimulator whose vehicles are moved by restage(), not driven: each step every vehicle
// is on the next edge of its route (the one the navigator set last), 30 m before its end; at the
// end of its route it arrives and a new vehicle departs on the next random OD pair.
class StagedSimulator {
 public:
  StagedSimulator(const bench::SumoInstance& inst, std::size_t vehicles) : inst_(&inst) {
    Dijkstra<StaticDigraph, double> search(inst.tg.graph);
    for (const auto& [s, t] : random_reachable_pairs(inst.tg.graph, inst.time, 1000, 7)) {
      if (const auto p = search.shortest_path(inst.time, s, t); p && p->nodes.size() >= 3) {
        trips_.push_back(p->nodes);
      }
    }
    for (std::size_t i = 0; i < vehicles; ++i) depart(i);
    free_ = road::edge_free_flow_times(inst.net, inst.tg);
    observations_.resize(free_.size());
    next_observations();
  }

  double time() const { return now_; }
  double step_length() const { return 1; }
  const std::vector<std::string>& departed() const { return departed_; }
  const std::vector<std::string>& arrived() const { return arrived_; }
  const std::vector<std::string>& vanished() const { return none_; }
  std::optional<navigate::VehiclePosition> position(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) return std::nullopt;
    const Vehicle& v = vehicles_[it->second];
    const double length = inst_->net.edge_length(inst_->tg.edge[v.route[v.at]]);
    return navigate::VehiclePosition{v.route[v.at], std::min(30.0, length), v.route, v.at};
  }
  traffic::EdgeObservation observe(NodeId e) const { return observations_[e.index()]; }
  std::optional<double> signal_wait(ArcId) const { return std::nullopt; }
  bool set_route(const std::string& name, std::span<const NodeId> route) {
    Vehicle& v = vehicles_[index_.at(name)];
    v.route.assign(route.begin(), route.end());
    v.at = 0;
    return true;
  }

  // Every vehicle one edge on, or arrived and replaced (the clock stays: no interval closes).
  void restage() {
    departed_.clear();
    arrived_.clear();
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      Vehicle& v = vehicles_[i];
      if (v.at + 2 < v.route.size()) {
        ++v.at;
        continue;
      }
      arrived_.push_back(v.name);
      index_.erase(v.name);
      depart(i);
    }
  }
  // Half a minute on: the next interval's observations, random congestion up to 4 x free flow.
  void advance() {
    now_ += 30;
    next_observations();
  }

 private:
  struct Vehicle {
    std::string name;
    std::vector<NodeId> route;
    std::size_t at = 0;
  };

  void depart(std::size_t i) {
    if (vehicles_.size() <= i) vehicles_.resize(i + 1);
    Vehicle& v = vehicles_[i];
    v.name = "veh";
    v.name += std::to_string(trips_started_);
    v.route = trips_[(trips_started_ * 7919) % trips_.size()];
    v.at = 0;
    ++trips_started_;
    index_[v.name] = i;
    departed_.push_back(v.name);
  }
  void next_observations() {
    std::uniform_real_distribution<double> ratio(1.0, 4.0);
    for (std::size_t v = 0; v < free_.size(); ++v) {
      observations_[v] = {-1, 1, free_[v] * ratio(rng_), 1};
    }
  }

  const bench::SumoInstance* inst_;
  std::vector<std::vector<NodeId>> trips_;
  std::vector<Vehicle> vehicles_;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<std::string> departed_, arrived_, none_;
  std::size_t trips_started_ = 0;
  std::vector<double> free_;
  std::vector<traffic::EdgeObservation> observations_;
  std::mt19937_64 rng_{11};
  double now_ = 0;
};

void run_decisions(benchmark::State& state, std::size_t vehicles, bool coordination,
                   std::size_t threads, double horizon = navigate::NavigatorOptions{}.horizon,
                   const char* network = "ingolstadt21") {
  const bench::SumoInstance* inst = bench::sumo_instance(network);
  if (inst == nullptr) {
    state.SkipWithError((std::string(network) + " not found under ../shared").c_str());
    return;
  }
  StagedSimulator sim(*inst, vehicles);
  decision::BayesianPolicy policy;
  navigate::NavigatorOptions options;
  options.coordination.enabled = coordination;
  options.threads = threads;
  options.horizon = horizon;
  options.max_speed_factor = 0;
  options.redecide_unchanged = true;
  navigate::Navigator nav(inst->net, inst->tg, sim, policy, options);
  for (int i = 0; i < 20; ++i) {  // ten minutes of observations
    sim.advance();
    nav.update();
  }
  std::vector<double> latency;  // us per update() that decided exactly once
  std::vector<double> touched;  // nodes its alternatives searches touched
  for (auto _ : state) {
    for (const std::string& name : sim.departed()) nav.control(name);
    const std::size_t before = nav.stats().decisions, nodes_before = nav.stats().search_nodes;
    const auto start = std::chrono::steady_clock::now();
    nav.update();
    const auto stop = std::chrono::steady_clock::now();
    if (vehicles == 1 && nav.stats().decisions == before + 1) {
      latency.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      touched.push_back(static_cast<double>(nav.stats().search_nodes - nodes_before));
    }
    sim.restage();
  }
  auto at = [](std::vector<double>& v, std::size_t percent) {
    std::sort(v.begin(), v.end());
    return v[v.size() * percent / 100];
  };
  if (!latency.empty()) {
    state.counters["p50_us"] = at(latency, 50);
    state.counters["p95_us"] = at(latency, 95);
    state.counters["nodes_p50"] = at(touched, 50);
    state.counters["nodes_p95"] = at(touched, 95);
  }
  const double decisions = static_cast<double>(nav.stats().decisions);
  state.counters["decisions_per_update"] =
      benchmark::Counter(decisions / static_cast<double>(state.iterations()));
  // Seconds per decision (printed with an SI prefix: 95u is 95 us).
  state.counters["time_per_decision"] =
      benchmark::Counter(decisions, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_DecisionPoint(benchmark::State& state) {
  run_decisions(state, 1, state.range(0) != 0, 1, static_cast<double>(state.range(1)));
}

// The same on Bad Hersfeld's town network (4,057 car edges): what a decision costs on a network
// five times Ingolstadt21's.
void BM_DecisionPointCity(benchmark::State& state) {
  run_decisions(state, 1, state.range(0) != 0, 1, static_cast<double>(state.range(1)),
                "badhersfeld");
}

void BM_DecisionBatch(benchmark::State& state) {
  run_decisions(state, 100, state.range(0) != 0, static_cast<std::size_t>(state.range(1)));
}

}  // namespace

BENCHMARK(BM_DecisionPoint)
    ->ArgNames({"coordination", "horizon"})
    ->ArgsProduct({{0, 1}, {300, 0}})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_DecisionPointCity)
    ->ArgNames({"coordination", "horizon"})
    ->ArgsProduct({{0, 1}, {300}})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_DecisionBatch)
    ->ArgNames({"coordination", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
