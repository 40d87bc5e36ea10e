// The dynroute-ksp tool without its main(): options, their checks and the run, so that the
// command-line fuzzer (tests/fuzz/fuzz_cli.cpp) drives the same code as the tool.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/search/random_pairs.hpp"

namespace ksp_tool {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Options {
  std::string graph;
  std::string format;
  std::string grid;
  std::string from;
  std::string to;
  int k = 1;
  std::string algorithm = "exact";
  double theta = 0.5;
  double time_cap_ms = 0;  // yen only; 0 = none
  std::size_t repeat = 0;  // 0: one query, --from to --to
  std::uint64_t random_pairs_seed = 0;
  bool json = false;
};

inline bool is_alternatives(const std::string& algorithm) {
  return algorithm == "exact_filter" || algorithm == "esx" || algorithm == "penalty";
}

inline std::uint64_t parse_id(const std::string& text, const char* flag) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || text[0] == '-') {
    throw dynroute::InvalidArgument(std::string(flag) + " '" + text + "' is not a node id");
  }
  return v;
}

inline std::pair<std::size_t, std::size_t> parse_grid(const std::string& spec) {
  const std::size_t x = spec.find('x');
  if (x == std::string::npos)
    throw dynroute::InvalidArgument("--grid '" + spec + "': expected RxC, e.g. 300x300");
  return {parse_id(spec.substr(0, x), "--grid rows"),
          parse_id(spec.substr(x + 1), "--grid columns")};
}

// The one JSON form of a path: its cost and its nodes (or SUMO edges, as describe() gives them).
template <class Dist, class Describe>
nlohmann::json path_json(const dynroute::PathView<Dist>& path, const Describe& describe) {
  nlohmann::json p = describe(path.nodes);
  p["cost"] = path.cost;
  return p;
}

// The query objects of one algorithm on one loaded graph, reused by every query.
template <class W>
class Solver {
 public:
  using Dist = dynroute::distance_for_t<W>;

  Solver(const dynroute::StaticDigraph& g, const W& w, const Options& o)
      : g_(g), w_(w), o_(o), ksp_(g), alternatives_(g) {
    alternatives_options_.k = static_cast<std::size_t>(o.k);
    alternatives_options_.theta = o.theta;
    if (is_alternatives(o.algorithm)) {
      alternatives_options_.method = dynroute::parse_alternatives_method(o.algorithm);
    }
  }

  // Runs one query; its results stay readable until the next run().
  void run(dynroute::NodeId s, dynroute::NodeId t) {
    const auto k = static_cast<std::size_t>(o_.k);
    if (is_alternatives(o_.algorithm)) {
      alternative_paths_ = alternatives_.run(w_, w_, s, t, alternatives_options_);
    } else if (o_.algorithm == "yen") {
      std::optional<Clock::time_point> deadline;
      if (o_.time_cap_ms > 0) {
        deadline = Clock::now() +
                   std::chrono::microseconds(static_cast<std::int64_t>(o_.time_cap_ms * 1000));
      }
      yen_ = dynroute::yen_k_shortest_paths(g_, w_, s, t, k, deadline);
    } else {
      shortest_paths_ = ksp_.run(w_, s, t, k);
    }
  }

  std::size_t num_paths() const {
    if (alternative_paths_) return alternative_paths_->size();
    if (o_.algorithm == "yen") return yen_.paths.size();
    return shortest_paths_.size();
  }

  // The last query's paths, with what the algorithm adds to each (stretch, similarity).
  template <class Describe>
  void write(nlohmann::json& out, const Describe& describe) const {
    out["paths"] = nlohmann::json::array();
    if (alternative_paths_) {
      const auto& r = *alternative_paths_;
      for (std::size_t i = 0; i < r.size(); ++i) {
        nlohmann::json p = path_json(r[i], describe);
        p["stretch"] = r.stretch(i);
        p["similarity"] = nlohmann::json::array();
        for (std::size_t j = 0; j < r.size(); ++j) p["similarity"].push_back(r.similarity(i, j));
        out["paths"].push_back(std::move(p));
      }
      out["theta"] = o_.theta;
      out["searches"] = r.searches();
      out["budget_exhausted"] = r.budget_exhausted();
    } else if (o_.algorithm == "yen") {
      for (const auto& path : yen_.paths) {
        out["paths"].push_back(
            path_json(dynroute::PathView<Dist>{path.nodes, path.arcs, path.cost}, describe));
      }
      out["timed_out"] = yen_.timed_out;
    } else {
      for (std::size_t i = 0; i < shortest_paths_.size(); ++i) {
        out["paths"].push_back(path_json(shortest_paths_[i], describe));
      }
    }
  }

 private:
  const dynroute::StaticDigraph& g_;
  const W& w_;
  const Options& o_;
  dynroute::KShortestPathsQuery<dynroute::StaticDigraph, Dist> ksp_;
  dynroute::AlternativesQuery<dynroute::StaticDigraph, Dist> alternatives_;
  dynroute::AlternativesOptions alternatives_options_;
  dynroute::KShortestPathsView<Dist> shortest_paths_;
  std::optional<dynroute::AlternativesView<Dist>> alternative_paths_;
  dynroute::YenResult<Dist> yen_;
};

// {"queries", "median_us", "p95_us", "max_us"} of per-query times (nearest-rank percentiles).
inline nlohmann::json time_summary(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(us.size())));
    return us[std::min(us.size() - 1, i == 0 ? 0 : i - 1)];
  };
  return {{"queries", us.size()},
          {"median_us", rank(0.5)},
          {"p95_us", rank(0.95)},
          {"max_us", us.back()}};
}

// Runs the query of the options on (g, w): one from s to t, or --repeat random pairs.
// describe(nodes) gives a path's "nodes" or "edges". The query objects are made before any clock
// starts, as a long-running user makes them once.
template <class W, class Describe>
nlohmann::json query(const dynroute::StaticDigraph& g, const W& w, dynroute::NodeId s,
                     dynroute::NodeId t, const Options& o, const Describe& describe) {
  Solver<W> solver(g, w, o);
  nlohmann::json out;
  if (o.repeat > 0) {
    const auto pairs = dynroute::random_reachable_pairs(g, w, o.repeat, o.random_pairs_seed);
    solver.run(pairs.front().first, pairs.front().second);  // scratch grows to its size once
    std::vector<double> us;
    std::size_t paths = 0;
    for (const auto& [from, to] : pairs) {
      const auto t0 = Clock::now();
      solver.run(from, to);
      us.push_back(ms_since(t0) * 1000.0);
      paths += solver.num_paths();
    }
    out["repeat"] = time_summary(std::move(us));
    out["repeat"]["seed"] = o.random_pairs_seed;
    out["repeat"]["paths"] = paths;
    out["query_ms"] = out["repeat"]["median_us"].get<double>() / 1000.0;
  } else {
    const auto t0 = Clock::now();
    solver.run(s, t);
    out["query_ms"] = ms_since(t0);
    solver.write(out, describe);
  }
  out["algorithm"] = o.algorithm;
  out["graph"] = {{"nodes", g.num_nodes()}, {"arcs", g.num_arcs()}};
  return out;
}

// A graph with integer weights whose file ids start at first_id.
inline nlohmann::json run_numeric(const dynroute::WeightedGraph<std::uint32_t>& wg,
                                  std::uint32_t first_id, const Options& o) {
  const std::size_t n = wg.graph.num_nodes();
  auto node = [&](const std::string& text, const char* flag) {
    const std::uint64_t id = parse_id(text, flag);
    if (id < first_id || id - first_id >= n) {
      throw dynroute::InvalidArgument(std::string(flag) + " " + text + " is out of range [" +
                                      std::to_string(first_id) + ", " +
                                      std::to_string(n - 1 + first_id) + "]");
    }
    return dynroute::NodeId(static_cast<std::uint32_t>(id - first_id));
  };
  const dynroute::NodeId s = o.repeat > 0 ? dynroute::NodeId() : node(o.from, "--from");
  const dynroute::NodeId t = o.repeat > 0 ? dynroute::NodeId() : node(o.to, "--to");
  return query(wg.graph, wg.weight, s, t, o, [&](std::span<const dynroute::NodeId> path) {
    nlohmann::json nodes = nlohmann::json::array();
    for (dynroute::NodeId v : path) nodes.push_back(v.value() + first_id);
    return nlohmann::json{{"nodes", nodes}};
  });
}

inline nlohmann::json run_sumo(const Options& o, double& load_ms) {
  const auto t0 = Clock::now();
  const dynroute::road::RoadNetwork net = dynroute::io::read_sumo_net(o.graph);
  const dynroute::road::TurnGraph tg = dynroute::road::build_turn_graph(net);
  const auto w = dynroute::road::free_flow_times(net, tg);
  load_ms = ms_since(t0);
  const dynroute::NodeId s = o.repeat > 0 ? dynroute::NodeId() : tg.node_of(net, o.from);
  const dynroute::NodeId t = o.repeat > 0 ? dynroute::NodeId() : tg.node_of(net, o.to);
  return query(tg.graph, w, s, t, o, [&](std::span<const dynroute::NodeId> path) {
    return nlohmann::json{{"edges", tg.route(net, {path.begin(), path.end()})}};
  });
}

inline nlohmann::json run(const Options& o) {
  if (o.k < 1) {
    throw dynroute::InvalidArgument("-k " + std::to_string(o.k) + ": ask for at least one path");
  }
  double load_ms = 0;
  nlohmann::json out;
  if (!o.grid.empty()) {
    const auto [rows, cols] = parse_grid(o.grid);
    const auto t0 = Clock::now();
    const auto wg = dynroute::io::make_grid(rows, cols);
    load_ms = ms_since(t0);
    out = run_numeric(wg, 0, o);
  } else if (o.format == "sumo") {
    out = run_sumo(o, load_ms);
  } else {
    const auto t0 = Clock::now();
    const dynroute::io::TextGraph tgph = o.format == "dimacs" ? dynroute::io::read_dimacs(o.graph)
                                                              : dynroute::io::read_pace(o.graph);
    load_ms = ms_since(t0);
    out = run_numeric(tgph.weighted, tgph.first_id, o);
  }
  if (o.repeat == 0) {
    out["from"] = o.from;
    out["to"] = o.to;
  }
  out["k"] = o.k;
  out["load_ms"] = load_ms;
  return out;
}

inline void print_text(const nlohmann::json& r) {
  std::cout << "graph: " << r["graph"]["nodes"] << " nodes, " << r["graph"]["arcs"]
            << " arcs (loaded in " << r["load_ms"].get<double>() << " ms)\n";
  if (r.contains("repeat")) {
    const auto& rep = r["repeat"];
    std::cout << r["algorithm"].get<std::string>() << ", k = " << r["k"] << ": " << rep["queries"]
              << " random reachable pairs (seed " << rep["seed"] << "), per query: median "
              << rep["median_us"].get<double>() << " us, p95 " << rep["p95_us"].get<double>()
              << " us, max " << rep["max_us"].get<double>() << " us\n";
    return;
  }
  if (r["paths"].empty()) {
    std::cout << r["to"].get<std::string>() << " is unreachable from "
              << r["from"].get<std::string>() << "\n";
  }
  for (const auto& p : r["paths"]) {
    const auto& seq = p.contains("edges") ? p["edges"] : p["nodes"];
    std::cout << "cost " << p["cost"];
    if (p.contains("stretch")) std::cout << " (stretch " << p["stretch"].get<double>() << ")";
    std::cout << ", " << seq.size() << (p.contains("edges") ? " edges" : " nodes") << ":";
    // Long paths are shown by their ends; --json prints them whole.
    for (std::size_t i = 0; i < seq.size(); ++i) {
      if (seq.size() > 16 && i == 8) {
        std::cout << " ... (" << seq.size() - 12 << " more)";
        i = seq.size() - 4;
      }
      std::cout << " " << seq[i].dump();
    }
    std::cout << "\n";
  }
  if (r.contains("theta")) {
    std::cout << "pairwise similarity (max " << r["theta"].get<double>() << "):\n";
    for (const auto& p : r["paths"]) std::cout << "  " << p["similarity"].dump() << "\n";
  }
  if (r.value("timed_out", false)) std::cout << "stopped at the time cap\n";
  std::cout << r["algorithm"].get<std::string>() << " query: " << r["query_ms"].get<double>()
            << " ms\n";
}

// The options of the command line, bound to o.
inline void add_options(CLI::App& app, Options& o) {
  auto* graph = app.add_option("--graph", o.graph, "input graph file (.gr, .net.xml, .net.xml.gz)");
  auto* grid =
      app.add_option("--grid", o.grid, "generated R x C grid with splitmix weights, e.g. 300x300");
  app.add_option("--format", o.format, "format of --graph")
      ->check(CLI::IsMember({"dimacs", "pace", "sumo"}));
  auto* from = app.add_option("--from", o.from, "source (node id, or SUMO edge id)");
  auto* to = app.add_option("--to", o.to, "target (node id, or SUMO edge id)");
  app.add_option("-k", o.k, "number of paths (default 1)");
  app.add_option("--algorithm", o.algorithm,
                 "exact (k shortest simple paths, default), yen (textbook reference), or the "
                 "alternatives methods exact_filter, esx, penalty")
      ->check(CLI::IsMember({"exact", "yen", "exact_filter", "esx", "penalty"}));
  app.add_option("--theta", o.theta, "alternatives: maximum pairwise similarity (default 0.5)");
  app.add_option("--time-cap-ms", o.time_cap_ms, "yen: stop after this many ms (timed_out: true)");
  auto* repeat = app.add_option("--repeat", o.repeat,
                                "time N queries between random reachable pairs, query objects "
                                "reused; prints per-query median, p95 and max instead of paths");
  app.add_option("--random-pairs", o.random_pairs_seed, "seed of the --repeat pairs (default 0)")
      ->needs(repeat);
  app.add_flag("--json", o.json, "print one JSON object");
  graph->excludes(grid);
  repeat->excludes(from)->excludes(to);
}

// The checks CLI11 cannot express, after parsing: CLI::ValidationError naming the option.
inline void check_options(const Options& o) {
  if (o.grid.empty() && o.graph.empty())
    throw CLI::ValidationError("one of --graph or --grid is required");
  if (!o.graph.empty() && o.format.empty())
    throw CLI::ValidationError("--graph needs --format dimacs|pace|sumo");
  if (o.repeat == 0 && (o.from.empty() || o.to.empty()))
    throw CLI::ValidationError("--from and --to are required (or --repeat N)");
  // Found by fuzzing: 1e925 (inf) was cast to an integer of microseconds, undefined behaviour.
  if (!(o.time_cap_ms >= 0 && o.time_cap_ms <= 1e12)) {
    throw CLI::ValidationError("--time-cap-ms " + std::to_string(o.time_cap_ms) +
                               ": need a number of ms in [0, 1e12]");
  }
}

}  // namespace ksp_tool
