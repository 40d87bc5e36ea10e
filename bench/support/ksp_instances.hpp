// The k-shortest-paths benchmark instances, shared by bench/ksp_*.cpp and bench/alternatives.cpp so
// every system runs on exactly the same graphs, weights, sources, targets and k.
//
//   grid_<side>          splitmix grid side x side, node 0 -> the opposite corner, k = 10
//   grid300_k<k>         splitmix grid 300 x 300, 0 -> 89999, k in 1 .. 100
//   dimacs_<NAME>        DIMACS topology (PACE file, splitmix weights, ids as in the file):
//                        NY 1 -> 84336 (the query); COL, FLA, NW 1 -> n / 3; k = 10
//   sumo_<name>          SUMO turn graph, free-flow travel times: Ingolstadt21 from -30482615#4 to
//                        -315358244 (the paper's request OD); Bad Hersfeld from its first car edge
//                        to the car edge farthest from it in free-flow time; k = 10
// Shared-data instances are skipped (with a message) when ../shared is absent.
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "instances.hpp"

namespace dynroute::bench {

struct KspInstance {
  std::string name;
  std::size_t size = 0;  // nodes, for the chart
  std::size_t k = 10;
  // Loads (once) and returns the graph; nullptr if its data is missing.
  std::function<const StaticDigraph*()> graph;
  bool integer_weights = true;
  NodeId s, t;
  std::function<const ArcArray<std::uint32_t>*()> int_weights;
  std::function<const ArcArray<double>*()> real_weights;
};

struct SumoInstance {
  road::RoadNetwork net;
  road::TurnGraph tg;
  ArcArray<double> time;
  NodeId s, t;
};

inline const SumoInstance* sumo_instance(const std::string& which) {
  static std::map<std::string, std::unique_ptr<SumoInstance>> cache;
  auto it = cache.find(which);
  if (it != cache.end()) return it->second.get();
  const std::map<std::string, std::string> files = {
      {"ingolstadt21", "data/resco/ingolstadt21/ingolstadt21.net.xml"},
      {"cologne3", "data/resco/cologne3/cologne3.net.xml"},
      {"badhersfeld", "data/roadgraphs/sumo_badhersfeld/osm_edited.net.xml.gz"}};
  const auto path = shared_dir() / files.at(which);
  std::unique_ptr<SumoInstance> inst;
  if (std::filesystem::exists(path)) {
    inst = std::make_unique<SumoInstance>();
    inst->net = io::read_sumo_net(path.string());
    inst->tg = road::build_turn_graph(inst->net);
    inst->time = road::free_flow_times(inst->net, inst->tg);
    if (which == "ingolstadt21") {
      inst->s = inst->tg.node_of(inst->net, "-30482615#4");
      inst->t = inst->tg.node_of(inst->net, "-315358244");
    } else {
      inst->s = NodeId(0);
      Dijkstra<StaticDigraph, double> d(inst->tg.graph);
      d.grow_tree(inst->time, inst->s);
      NodeId far = inst->s;
      for (NodeId v : d.touched_nodes()) {
        if (d.distance(v) > d.distance(far)) far = v;
      }
      inst->t = far;
    }
  }
  return (cache[which] = std::move(inst)).get();
}

inline const io::TextGraph* dimacs(const std::string& name) {
  if (name == "NY") return new_york();
  static std::map<std::string, std::unique_ptr<io::TextGraph>> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second.get();
  std::unique_ptr<io::TextGraph> g;
  const auto xz = shared_dir() / ("data/roadgraphs/dimacs9_pace16/" + name + ".gr.xz");
  if (std::filesystem::exists(xz)) {
    const auto out = std::filesystem::temp_directory_path() / ("dynroute-bench-" + name + ".gr");
    const std::string cmd = "xz -dc '" + xz.string() + "' > '" + out.string() + "'";
    if (std::system(cmd.c_str()) == 0)
      g = std::make_unique<io::TextGraph>(io::read_pace(out.string()));
    std::filesystem::remove(out);
  }
  return (cache[name] = std::move(g)).get();
}

// Every instance, in the order the report lists them.
inline const std::vector<KspInstance>& ksp_instances() {
  static const std::vector<KspInstance> all = [] {
    std::vector<KspInstance> v;
    auto add_grid = [&](std::size_t side, std::size_t k, std::string name) {
      KspInstance i;
      i.name = std::move(name);
      i.size = side * side;
      i.k = k;
      i.graph = [side] { return &grid(side).graph; };
      i.int_weights = [side] { return &grid(side).weight; };
      i.s = NodeId(0);
      i.t = NodeId(static_cast<std::uint32_t>(side * side - 1));
      v.push_back(std::move(i));
    };
    for (std::size_t side : {50, 100, 150, 200, 250, 300})
      add_grid(side, 10, "grid_" + std::to_string(side));
    for (std::size_t k : {1, 2, 5, 20, 50, 100}) add_grid(300, k, "grid300_k" + std::to_string(k));
    for (const char* name : {"NY", "COL", "FLA", "NW"}) {
      KspInstance i;
      i.name = std::string("dimacs_") + name;
      const std::string n(name);
      i.graph = [n]() -> const StaticDigraph* {
        const io::TextGraph* g = dimacs(n);
        return g ? &g->weighted.graph : nullptr;
      };
      i.int_weights = [n]() -> const ArcArray<std::uint32_t>* {
        const io::TextGraph* g = dimacs(n);
        return g ? &g->weighted.weight : nullptr;
      };
      const std::map<std::string, std::size_t> nodes = {
          {"NY", 264346}, {"COL", 435666}, {"FLA", 1070376}, {"NW", 1207945}};
      i.size = nodes.at(n);
      i.s = NodeId(0);  // file id 1
      i.t = NodeId(static_cast<std::uint32_t>(n == "NY" ? 84336 - 1 : nodes.at(n) / 3 - 1));
      v.push_back(std::move(i));
    }
    for (const char* name : {"ingolstadt21", "badhersfeld"}) {
      KspInstance i;
      i.name = std::string("sumo_") + name;
      const std::string n(name);
      i.integer_weights = false;
      i.size = n == "ingolstadt21" ? 853 : 4057;
      i.graph = [n]() -> const StaticDigraph* {
        const SumoInstance* s = sumo_instance(n);
        return s ? &s->tg.graph : nullptr;
      };
      i.real_weights = [n]() -> const ArcArray<double>* {
        const SumoInstance* s = sumo_instance(n);
        return s ? &s->time : nullptr;
      };
      v.push_back(std::move(i));
    }
    return v;
  }();
  return all;
}

// The instance's endpoints (SUMO instances know theirs only once loaded).
inline std::pair<NodeId, NodeId> endpoints(const KspInstance& i) {
  if (!i.integer_weights) {
    const SumoInstance* s = sumo_instance(i.name.substr(5));
    return {s->s, s->t};
  }
  return {i.s, i.t};
}

template <class Dist>
std::string cost_label(const std::vector<Dist>& costs) {
  std::ostringstream out;
  out.precision(12);
  for (std::size_t i = 0; i < costs.size(); ++i) out << (i ? "," : "") << costs[i];
  return out.str();
}

// Calls run(graph, weights, s, t, k) with the instance's metric; skips if the data is missing.
template <class Run>
void with_instance(benchmark::State& state, const KspInstance& inst, Run&& run) {
  const StaticDigraph* g = inst.graph();
  if (g == nullptr) {
    state.SkipWithError("instance data not found under ../shared");
    return;
  }
  const auto [s, t] = endpoints(inst);
  state.counters["nodes"] = static_cast<double>(g->num_nodes());
  state.counters["k"] = static_cast<double>(inst.k);
  if (inst.integer_weights) {
    run(*g, *inst.int_weights(), s, t, inst.k);
  } else {
    run(*g, *inst.real_weights(), s, t, inst.k);
  }
}

// The cap for peers that can take minutes (seconds; DYNROUTE_BENCH_CAP_S overrides).
inline double peer_cap_seconds() {
  if (const char* env = std::getenv("DYNROUTE_BENCH_CAP_S"); env != nullptr) return std::atof(env);
  return 10.0;
}

enum class Runs { repeated, capped, capped_manual_time };

// Registers family/<instance> for every instance: repeated runs report the median of 5; capped
// runs are one iteration (manual time: the body reports its own time with SetIterationTime).
template <class F>
void register_one(const char* family, const KspInstance& inst, F&& body, Runs runs) {
  auto* b = benchmark::RegisterBenchmark((std::string(family) + "/" + inst.name).c_str(),
                                         [&inst, body](benchmark::State& st) { body(st, inst); });
  b->Unit(benchmark::kMillisecond);
  if (runs == Runs::repeated) {
    b->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
  } else if (runs == Runs::capped) {
    b->UseRealTime()->Iterations(1);
  } else {
    b->UseManualTime()->Iterations(1);
  }
}

template <class F>
void register_per_instance(const char* family, F&& body, Runs runs,
                           std::function<bool(const KspInstance&)> keep = {}) {
  for (const KspInstance& inst : ksp_instances()) {
    if (!keep || keep(inst)) register_one(family, inst, body, runs);
  }
}

}  // namespace dynroute::bench
