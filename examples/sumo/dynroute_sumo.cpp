// dynroute-sumo: the navigator in SUMO, against SUMO's static routes and its rerouting device.
//
//   dynroute-sumo --scenario manhattan --policy bayes --penetration 0.3 --seed 1 --out runs/bayes
//   dynroute-sumo --sumocfg grid4x4.sumocfg --policy sumo-rerouting --rerouting-period 60 ...
//   dynroute-sumo compare runs/static runs/sumo-rerouting runs/bayes [--chart chart.png]
//
// The controlled vehicles are drawn with the seed from the demand in file order (each with
// probability --penetration): the same vehicles in every mode. `static` leaves them on their
// routes, `sumo-rerouting` gives exactly them SUMO's rerouting device (--device.rerouting.explicit)
// with period --rerouting-period, set per vehicle at its departure (a global period would reach
// every trip: SUMO gives each one a routing device for its first route), argmin / rules / bayes
// route them with the navigator. --request FROM:TO:SHARE rewrites that share of the demand to one
// origin and destination (request.hpp), a group of its own and controlled in every mode.
// Prints the per-group table (all, controlled, uncontrolled, requested) and
// writes DIR/metrics.json, DIR/decisions.jsonl and DIR/tripinfo.xml. libsumo by default, --traci
// for libtraci over TCP. Exit status: 0, 2 for bad arguments or input, 3 when SUMO failed mid-run
// (the metrics gathered so far are still written, "complete": false).
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <unordered_set>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "sumo/backends.hpp"
#include "sumo/compare.hpp"
#include "sumo/options.hpp"
#include "sumo/request.hpp"
#include "sumo/scenario.hpp"
#include "sumo/tripinfo.hpp"

namespace {

using namespace sumo_driver;
namespace fs = std::filesystem;

Scenario load_scenario(const Options& o) {
  Scenario s = o.sumocfg.empty() ? generate_manhattan(fs::path(o.out) / "scenario", 42)
                                 : read_sumocfg(o.sumocfg);
  s.end = std::min(s.end, o.demand_until);
  return s;
}

std::vector<std::string> demand_ids(const Scenario& s, const dynroute::road::RoadNetwork& net) {
  std::vector<std::string> files;
  for (const fs::path& file : s.additional) files.push_back(file.string());
  for (const fs::path& file : s.routes) files.push_back(file.string());
  std::vector<std::string> ids;
  for (const auto& d : dynroute::io::read_sumo_demand(files, net)) {
    if (d.depart >= s.begin && d.depart < s.end) ids.push_back(d.id);
  }
  return ids;
}

std::string joined(const std::vector<std::string>& ids) {
  std::string out;
  for (const auto& id : ids) {
    if (!out.empty()) out += ',';
    out += id;
  }
  return out;
}

// When the run stops: --end, else the configuration's end plus half an hour for the vehicles
// still driving then (later departures are inserted but counted in no group), else a day.
double end_of(const Options& o, const Scenario& s) {
  if (o.end > 0) return o.end;
  return std::isfinite(s.end) ? s.end + 1800 : s.begin + 86400;
}

std::vector<std::string> sumo_command(const Options& o, const Scenario& s,
                                      const std::vector<std::string>& controlled) {
  std::vector<std::string> cmd = {"sumo"};
  cmd.insert(cmd.end(), s.sumo_input.begin(), s.sumo_input.end());
  const std::string tripinfo = (fs::path(o.out) / "tripinfo.xml").string();
  const std::vector<std::string> options = {"--tripinfo-output",
                                            tripinfo,
                                            "--begin",
                                            std::to_string(s.begin),
                                            "--tripinfo-output.write-unfinished",
                                            "true",
                                            "--seed",
                                            std::to_string(o.seed),
                                            "--end",
                                            std::to_string(end_of(o, s)),
                                            "--no-step-log",
                                            "true",
                                            "--no-warnings",
                                            "true",
                                            "--duration-log.disable",
                                            "true"};
  cmd.insert(cmd.end(), options.begin(), options.end());
  std::vector<std::string> routes;
  for (const fs::path& file : s.routes) routes.push_back(file.string());
  cmd.insert(cmd.end(), {"--route-files", joined(routes)});  // overrides the configuration's
  cmd.insert(cmd.end(), o.sumo_args.begin(), o.sumo_args.end());
  if (o.policy == "sumo-rerouting" && !controlled.empty()) {
    cmd.insert(cmd.end(), {"--device.rerouting.explicit", joined(controlled)});
  }
  return cmd;
}

void print_table(const Options& o, const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  std::printf("policy %s, coordination %s, penetration %.2f, seed %llu\n", o.policy.c_str(),
              o.coordination.c_str(), o.penetration, static_cast<unsigned long long>(o.seed));
  std::printf("%-13s %6s %8s %9s %9s %9s %10s %10s %9s\n", "group", "count", "arrived", "travel s",
              "duration", "waiting", "time loss", "route m", "reroutes");
  for (const auto& [name, g] : rows) {
    std::printf("%-13s %6zu %8zu %9.1f %9.1f %9.1f %10.1f %10.1f %9ld\n", name.c_str(), g.count,
                g.arrived, g.travel_time, g.duration, g.waiting_time.value_or(0), g.time_loss,
                g.route_length, g.reroutes);
  }
}

nlohmann::json metrics_json(const Options& o, const DriveResult& r,
                            const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  nlohmann::json groups;
  for (const auto& [name, g] : rows) groups[name] = group_json(g);
  return {{"policy", o.policy},
          {"request", o.request.empty() ? nlohmann::json() : nlohmann::json(o.request)},
          {"coordination", o.coordination},
          {"penetration", o.penetration},
          {"seed", o.seed},
          {"rerouting_period", o.rerouting_period},
          {"complete", r.complete},
          {"end", r.end_time},
          {"groups", groups},
          {"decisions", driver_kit::decisions_json(r.stats)},
          {"llm", r.llm},
          {"sft", o.export_sft.empty()
                      ? nlohmann::json()
                      : nlohmann::json{{"file", o.export_sft}, {"records", r.sft.size()}}},
          {"timing",
           {{"wall_s", r.wall_s},
            {"llm_latency_ms", driver_kit::percentiles(r.llm_latency_ms)},
            {"sumo_steps_s", r.step_s},
            {"navigator_s", r.navigator_s},
            {"threads", o.threads},
            {"backend", o.traci ? "libtraci" : "libsumo"},
            {"latency_us", driver_kit::percentiles(r.latency_us)},
            {"samples", r.samples}}}};
}

// The vehicles of each group, in demand order, and the controlled ones as a set (for the driver).
struct Groups {
  std::vector<std::string> all, controlled, uncontrolled, requested;
  std::unordered_set<std::string> controlled_set;
};

// Draws the controlled (and, with --request, the requested) vehicles, and rewrites the demand
// into the output directory when --request or --demand-until asks for it.
Groups prepare_demand(const Options& o, Scenario& scenario,
                      const dynroute::road::RoadNetwork& net) {
  Groups g;
  g.all = demand_ids(scenario, net);
  g.controlled_set = driver_kit::draw_controlled(g.all, o.penetration, o.seed);
  std::unordered_set<std::string> requested;
  if (!o.request.empty() || std::isfinite(o.demand_until)) {
    DemandRewrite rewrite;
    rewrite.until = o.demand_until;
    if (!o.request.empty()) {
      rewrite.request = parse_request(o.request, net);
      rewrite.requested = draw_requested(g.all, rewrite.request.share, o.seed);
      requested = rewrite.requested;
      g.controlled_set.insert(requested.begin(), requested.end());
    }
    scenario.routes = rewrite_demand(scenario.routes, rewrite, fs::path(o.out) / "scenario");
  }
  for (const auto& id : g.all) {
    (g.controlled_set.count(id) ? g.controlled : g.uncontrolled).push_back(id);
    if (requested.count(id)) g.requested.push_back(id);
  }
  return g;
}

// What the driver and the navigator are told.
DriveOptions drive_options(const Options& o, const Scenario& scenario, const Groups& g) {
  DriveOptions d;
  d.sumo_command = sumo_command(o, scenario, g.controlled);
  d.policy = o.policy;
  d.controlled = g.controlled_set;
  d.vehicles = g.all.size();
  d.end = end_of(o, scenario);
  if (o.policy == "sumo-rerouting") d.rerouting_period = o.rerouting_period;
  d.navigator.threads = o.threads;
  d.navigator.signal_lookahead = o.signal_lookahead;
  d.navigator.decision_distance = o.decision_distance;
  d.navigator.redecide_unchanged = o.redecide_unchanged;
  d.navigator.max_speed_factor = o.max_speed_factor;
  d.navigator.k = o.alternatives;
  d.navigator.horizon = o.horizon;
  d.sample_period = o.sample_period;
  d.decisions_path = (fs::path(o.out) / "decisions.jsonl").string();
  d.navigator.coordination.enabled = o.coordination == "on";
  d.export_sft = !o.export_sft.empty();
#if defined(DYNROUTE_SUMO_LLM)
  d.llm_server.base_url = o.llm_url;
  d.llm_server.model = o.llm_model;
  d.llm_server.read_timeout = o.llm_timeout;
  d.llm.batch_deadline = o.llm_deadline;
  d.llm.max_concurrency = o.llm_concurrency;
  if (o.policy == "llm") dynroute::llm::OpenAiBackend{d.llm_server};  // a bad URL fails here
#else
  if (o.policy == "llm") {
    throw dynroute::Error(
        "--policy llm: this dynroute-sumo was built without dynroute::llm "
        "(apt-get install libcpp-httplib-dev, then reconfigure)");
  }
#endif
  return d;
}

// The model's share of the decisions; a warning when it made none, with the likeliest causes.
void report_llm(const Options& o, const DriveResult& r) {
  const auto by_model = r.llm["by_model"].get<std::size_t>();
  const auto fell_back = r.llm["fallback_total"].get<std::size_t>();
  std::printf("llm: %zu decisions by the model, %zu fell back, %zu requests, p50 %.0f ms\n",
              by_model, fell_back, r.llm["requests"].get<std::size_t>(),
              driver_kit::percentiles(r.llm_latency_ms)["p50"].get<double>());
  if (by_model > 0 || fell_back == 0) return;
  std::string causes;
  for (const auto& [cause, count] : r.llm["fallbacks"].items()) {
    if (count.get<std::size_t>() > 0)
      causes += " " + cause + " " + std::to_string(count.get<std::size_t>());
  }
  std::fprintf(stderr,
               "dynroute-sumo: WARNING: the model at %s made none of the %zu decisions: every one "
               "fell back to the rule-based policy (%s ).\n",
               o.llm_url.c_str(), fell_back, causes.c_str());
  const bool versioned = o.llm_url.find("/v1") != std::string::npos;
  const std::string hint =
      versioned ? "" : " Such servers answer under /v1: try --llm-url " + o.llm_url + "/v1";
  std::fprintf(stderr, "dynroute-sumo: is an OpenAI-compatible server running there?%s\n",
               hint.c_str());
}

// The table and the lines on the terminal; metrics.json, decisions.jsonl and the SFT files.
void report(const Options& o, const DriveResult& r,
            const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  print_table(o, rows);
  std::printf(
      "decisions %zu (applied %zu, refused by SUMO %zu), single routes %zu; junctions passed "
      "undecided: %zu with one way on, %zu with nothing new\n",
      r.stats.decisions, r.stats.applied, r.refused_routes, r.stats.single_route,
      r.stats.one_way_on, r.stats.unchanged);
  for (const auto& e : r.errors) {
    std::fprintf(stderr, "dynroute-sumo: vehicle '%s' at %.0f s: %s\n", e.vehicle.c_str(), e.time,
                 e.message.c_str());
  }
  std::ofstream(fs::path(o.out) / "metrics.json") << metrics_json(o, r, rows).dump(2) << "\n";
  if (!o.export_sft.empty()) {
    r.sft.write(o.export_sft);
    std::printf("fine-tuning records: %zu in %s (alpaca, sharegpt, dataset_info.json)\n",
                r.sft.size(), o.export_sft.c_str());
  }
  if (!r.llm.is_null()) report_llm(o, r);
}

int run(const Options& o) {
  Scenario scenario = load_scenario(o);
  const auto net = dynroute::io::read_sumo_net(scenario.net.string());
  const auto tg = dynroute::road::build_turn_graph(net);
  fs::create_directories(o.out);
  const Groups g = prepare_demand(o, scenario, net);
  const DriveOptions d = drive_options(o, scenario, g);
  const bool terminal = isatty(fileno(stderr)) != 0;
  const DriveResult r =
      o.traci ? drive_libtraci(net, tg, d, terminal) : drive_libsumo(net, tg, d, terminal);

  const auto trips = read_tripinfo((fs::path(o.out) / "tripinfo.xml").string(), !r.complete);
  std::vector<std::pair<std::string, GroupMetrics>> rows = {
      {"all", summarise(trips, g.all)},
      {"controlled", summarise(trips, g.controlled)},
      {"uncontrolled", summarise(trips, g.uncontrolled)}};
  if (!o.request.empty()) rows.emplace_back("requested", summarise(trips, g.requested));
  report(o, r, rows);
  if (!r.complete) {
    std::fprintf(stderr, "dynroute-sumo: SUMO stopped at %.0f s: %s (metrics so far written)\n",
                 r.end_time, r.failure.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A SUMO server (libtraci) or LLM server that dies mid-run must give a write error that ends
  // the run with its metrics, not a SIGPIPE that kills the driver before it writes them.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"dynroute-sumo: the dynroute navigator in SUMO"};
  Options o;
  add_run_options(app, o);
  std::vector<std::string> compare_dirs;
  std::string chart;
  CLI::App* compare = app.add_subcommand("compare", "print runs side by side and chart them");
  compare->add_option("dirs", compare_dirs, "output directories of dynroute-sumo runs")
      ->required()
      ->check(CLI::ExistingDirectory);
  compare->add_option("--chart", chart,
                      "write the bar chart here (default DIR1/../comparison.png)");
  return driver_kit::cli_main(
      app, argc, argv, "dynroute-sumo",
      [&] {
        if (!compare->parsed()) check_run_options(o);
      },
      [&] { return compare->parsed() ? compare_runs(compare_dirs, chart) : run(o); });
}
