// dynroute-ksp: k shortest paths, or k alternatives that differ, between two nodes of a road graph.
//
//   dynroute-ksp --grid 300x300 --from 0 --to 89999 -k 10 --json
//   dynroute-ksp --grid 300x300 --from 0 --to 89999 -k 10 --algorithm yen --time-cap-ms 60000
//   dynroute-ksp --graph ingolstadt21.net.xml --format sumo --from=-30482615#4 --to=-315358244
//                -k 3 --algorithm esx --theta 0.5
//   dynroute-ksp --graph NY.gr --format pace --from 1 --to 84336
//   dynroute-ksp --graph grid4x4.net.xml --format sumo --from top1B3 --to D2right2 --json
//
// Node ids are as in the input: 0-based for --grid, 1-based for DIMACS and PACE files, SUMO edge
// ids for SUMO nets. Exit status: 0 on success (also when the target is unreachable: "paths": []),
// 2 for bad arguments or unreadable input.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <iostream>
#include <optional>
#include <string>

#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_net.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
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
  bool json = false;
};

bool is_alternatives(const std::string& algorithm) {
  return algorithm == "exact_filter" || algorithm == "esx" || algorithm == "penalty";
}

std::uint64_t parse_id(const std::string& text, const char* flag) {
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

std::pair<std::size_t, std::size_t> parse_grid(const std::string& spec) {
  const std::size_t x = spec.find('x');
  if (x == std::string::npos)
    throw dynroute::InvalidArgument("--grid '" + spec + "': expected RxC, e.g. 300x300");
  return {parse_id(spec.substr(0, x), "--grid rows"),
          parse_id(spec.substr(x + 1), "--grid columns")};
}

void check_distinct(const Options& o) {
  if (o.from == o.to) {
    throw dynroute::InvalidArgument(
        "--from and --to are both '" + o.from +
        "': a route from a place to itself is empty or a loop; give two "
        "different nodes");
  }
}

// Runs the query of the options on (g, w); describe(path) gives the path's "nodes" or "edges".
template <class W, class Describe>
nlohmann::json query(const dynroute::StaticDigraph& g, const W& w, dynroute::NodeId s,
                     dynroute::NodeId t, const Options& o, Describe&& describe) {
  nlohmann::json out;
  out["paths"] = nlohmann::json::array();
  const auto k = static_cast<std::size_t>(o.k);
  const auto t0 = Clock::now();
  if (is_alternatives(o.algorithm)) {
    dynroute::AlternativesOptions ao;
    ao.method = dynroute::parse_alternatives_method(o.algorithm);
    ao.k = k;
    ao.theta = o.theta;
    const auto r = dynroute::alternatives(g, w, s, t, ao);
    out["query_ms"] = ms_since(t0);
    for (std::size_t i = 0; i < r.paths.size(); ++i) {
      nlohmann::json p = describe(r.paths[i]);
      p["cost"] = r.costs[i];
      p["stretch"] = r.stretch[i];
      p["similarity"] = r.similarity[i];
      out["paths"].push_back(std::move(p));
    }
    out["theta"] = o.theta;
    out["searches"] = r.searches;
    out["budget_exhausted"] = r.budget_exhausted;
  } else if (o.algorithm == "yen") {
    std::optional<Clock::time_point> deadline;
    if (o.time_cap_ms > 0) {
      deadline = t0 + std::chrono::microseconds(static_cast<std::int64_t>(o.time_cap_ms * 1000));
    }
    const auto r = dynroute::yen_k_shortest_paths(g, w, s, t, k, deadline);
    out["query_ms"] = ms_since(t0);
    out["timed_out"] = r.timed_out;
    for (const auto& path : r.paths) {
      nlohmann::json p = describe(path);
      p["cost"] = path.cost;
      out["paths"].push_back(std::move(p));
    }
  } else if (k == 1) {
    // One path: a forward Dijkstra stopping at t is the cheapest exact answer. Its scratch memory
    // is allocated before the clock starts, as a long-running user would allocate it once.
    dynroute::Dijkstra<dynroute::StaticDigraph, dynroute::distance_for_t<W>> search(g);
    const auto t1 = Clock::now();
    const auto path = search.shortest_path(w, s, t);
    out["query_ms"] = ms_since(t1);
    if (path) {
      nlohmann::json p = describe(*path);
      p["cost"] = path->cost;
      out["paths"].push_back(std::move(p));
    }
  } else {
    // The generator's scratch memory is allocated before the clock starts, as a long-running
    // user would allocate it once; query_ms is the search itself.
    dynroute::KShortestPathsGenerator gen(g, w, s, t);
    const auto t1 = Clock::now();
    std::vector<dynroute::Path<typename decltype(gen)::Dist>> paths;
    while (paths.size() < k) {
      auto path = gen.next();
      if (!path) break;
      paths.push_back(std::move(*path));
    }
    out["query_ms"] = ms_since(t1);
    for (const auto& path : paths) {
      nlohmann::json p = describe(path);
      p["cost"] = path.cost;
      out["paths"].push_back(std::move(p));
    }
  }
  out["algorithm"] = o.algorithm;
  out["graph"] = {{"nodes", g.num_nodes()}, {"arcs", g.num_arcs()}};
  return out;
}

// A graph with integer weights whose file ids start at first_id.
nlohmann::json run_numeric(const dynroute::WeightedGraph<std::uint32_t>& wg, std::uint32_t first_id,
                           const Options& o) {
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
  const dynroute::NodeId s = node(o.from, "--from");
  const dynroute::NodeId t = node(o.to, "--to");
  return query(wg.graph, wg.weight, s, t, o, [&](const auto& path) {
    nlohmann::json nodes = nlohmann::json::array();
    for (dynroute::NodeId v : path.nodes) nodes.push_back(v.value() + first_id);
    return nlohmann::json{{"nodes", nodes}};
  });
}

nlohmann::json run_sumo(const Options& o, double& load_ms) {
  const auto t0 = Clock::now();
  const dynroute::road::RoadNetwork net = dynroute::io::read_sumo_net(o.graph);
  const dynroute::road::TurnGraph tg = dynroute::road::build_turn_graph(net);
  const auto w = dynroute::road::free_flow_times(net, tg);
  load_ms = ms_since(t0);
  const dynroute::NodeId s = tg.node_of(net, o.from);
  const dynroute::NodeId t = tg.node_of(net, o.to);
  return query(tg.graph, w, s, t, o, [&](const auto& path) {
    return nlohmann::json{{"edges", tg.route(net, path.nodes)}};
  });
}

nlohmann::json run(const Options& o) {
  check_distinct(o);
  if (o.k < 1) {
    throw dynroute::InvalidArgument("-k " + std::to_string(o.k) + ": ask for at least one path");
  }
  double load_ms = 0;
  nlohmann::json out;
  if (!o.grid.empty()) {
    const auto [rows, cols] = parse_grid(o.grid);
    const auto t0 = Clock::now();
    const auto wg = dynroute::make_grid(rows, cols);
    load_ms = ms_since(t0);
    out = run_numeric(wg, 0, o);
  } else if (o.format == "sumo") {
    out = run_sumo(o, load_ms);
  } else {
    const auto t0 = Clock::now();
    const dynroute::TextGraph tgph =
        o.format == "dimacs" ? dynroute::read_dimacs(o.graph) : dynroute::read_pace(o.graph);
    load_ms = ms_since(t0);
    out = run_numeric(tgph.weighted, tgph.first_id, o);
  }
  out["from"] = o.from;
  out["to"] = o.to;
  out["k"] = o.k;
  out["load_ms"] = load_ms;
  return out;
}

void print_text(const nlohmann::json& r) {
  std::cout << "graph: " << r["graph"]["nodes"] << " nodes, " << r["graph"]["arcs"]
            << " arcs (loaded in " << r["load_ms"].get<double>() << " ms)\n";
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynroute-ksp: k shortest paths and alternatives on road graphs"};
  Options o;
  auto* graph = app.add_option("--graph", o.graph, "input graph file (.gr, .net.xml, .net.xml.gz)");
  auto* grid =
      app.add_option("--grid", o.grid, "generated R x C grid with splitmix weights, e.g. 300x300");
  app.add_option("--format", o.format, "format of --graph")
      ->check(CLI::IsMember({"dimacs", "pace", "sumo"}));
  app.add_option("--from", o.from, "source (node id, or SUMO edge id)")->required();
  app.add_option("--to", o.to, "target (node id, or SUMO edge id)")->required();
  app.add_option("-k", o.k, "number of paths (default 1)");
  app.add_option("--algorithm", o.algorithm,
                 "exact (k shortest simple paths, default), yen (textbook reference), or the "
                 "alternatives methods exact_filter, esx, penalty")
      ->check(CLI::IsMember({"exact", "yen", "exact_filter", "esx", "penalty"}));
  app.add_option("--theta", o.theta, "alternatives: maximum pairwise similarity (default 0.5)");
  app.add_option("--time-cap-ms", o.time_cap_ms, "yen: stop after this many ms (timed_out: true)");
  app.add_flag("--json", o.json, "print one JSON object");
  graph->excludes(grid);
  try {
    app.parse(argc, argv);
    if (o.grid.empty() && o.graph.empty())
      throw CLI::ValidationError("one of --graph or --grid is required");
    if (!o.graph.empty() && o.format.empty())
      throw CLI::ValidationError("--graph needs --format dimacs|pace|sumo");
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    const nlohmann::json result = run(o);
    if (o.json) {
      std::cout << result.dump() << "\n";
    } else {
      print_text(result);
    }
  } catch (const std::exception& e) {
    std::cerr << "dynroute-ksp: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
