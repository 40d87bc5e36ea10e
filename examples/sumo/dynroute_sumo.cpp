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
#include "sumo/request.hpp"
#include "sumo/scenario.hpp"
#include "sumo/tripinfo.hpp"

namespace {

using namespace sumo_driver;
namespace fs = std::filesystem;

struct Options {
  std::string sumocfg, scenario, policy = "bayes", out = "dynroute-sumo-out";
  std::string coordination = "off";
  std::string request;                 // FROM_EDGE:TO_EDGE:SHARE, see request.hpp
  double demand_until = INFINITY;      // vehicles departing from then on are left out
  std::vector<std::string> sumo_args;  // passed on to SUMO as they are
  std::string export_sft;              // fine-tuning records of the policy's decisions
  std::string llm_url = "http://127.0.0.1:8080/v1", llm_model = "local";
  double llm_timeout = 30, llm_deadline = 30;
  std::size_t llm_concurrency = 4;
  double penetration = 0.3, rerouting_period = 60;
  double end = 0;  // 0: see end_of
  double signal_lookahead = dynroute::navigate::NavigatorOptions{}.signal_lookahead;
  double decision_distance = dynroute::navigate::NavigatorOptions{}.decision_distance;
  std::size_t alternatives = dynroute::navigate::NavigatorOptions{}.k;
  double horizon = dynroute::navigate::NavigatorOptions{}.horizon;
  std::uint64_t seed = 1;
  std::size_t threads = 1;
  bool traci = false;
};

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
                g.arrived, g.travel_time, g.duration, g.waiting_time, g.time_loss, g.route_length,
                g.reroutes);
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
          {"decisions",
           {{"count", r.stats.decisions},
            {"applied", r.stats.applied},
            {"rejected_routes", r.refused_routes},
            {"single_route", r.stats.single_route},
            {"unroutable", r.stats.unroutable},
            {"vanished", r.stats.vanished}}},
          {"llm", r.llm},
          {"sft", o.export_sft.empty()
                      ? nlohmann::json()
                      : nlohmann::json{{"file", o.export_sft}, {"records", r.sft.size()}}},
          {"timing",
           {{"wall_s", r.wall_s},
            {"llm_latency_ms", navigation_report::percentiles(r.llm_latency_ms)},
            {"sumo_steps_s", r.step_s},
            {"navigator_s", r.navigator_s},
            {"threads", o.threads},
            {"backend", o.traci ? "libtraci" : "libsumo"},
            {"latency_us", navigation_report::percentiles(r.latency_us)}}}};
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
  g.controlled_set = navigation_report::draw_controlled(g.all, o.penetration, o.seed);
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
  d.navigator.k = o.alternatives;
  d.navigator.horizon = o.horizon;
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

// The table and the lines on the terminal; metrics.json, decisions.jsonl and the SFT files.
void report(const Options& o, const DriveResult& r,
            const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  print_table(o, rows);
  std::printf("decisions %zu (applied %zu, refused by SUMO %zu), single routes %zu\n",
              r.stats.decisions, r.stats.applied, r.refused_routes, r.stats.single_route);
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
  if (!r.llm.is_null()) {
    std::printf("llm: %zu decisions by the model, %zu fell back, %zu requests, p50 %.0f ms\n",
                r.llm["by_model"].get<std::size_t>(), r.llm["fallback_total"].get<std::size_t>(),
                r.llm["requests"].get<std::size_t>(),
                navigation_report::percentiles(r.llm_latency_ms)["p50"].get<double>());
  }
  std::ofstream log(fs::path(o.out) / "decisions.jsonl");
  for (const auto& line : r.decisions) log << line.dump() << "\n";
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

  const auto trips = read_tripinfo((fs::path(o.out) / "tripinfo.xml").string());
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

void add_run_options(CLI::App& app, Options& o) {
  auto* cfg = app.add_option("--sumocfg", o.sumocfg, "the SUMO configuration to run");
  auto* scenario = app.add_option("--scenario", o.scenario, "a built-in scenario: manhattan")
                       ->check(CLI::IsMember({"manhattan"}));
  cfg->excludes(scenario);
  app.add_option("--policy", o.policy,
                 "static, sumo-rerouting, argmin, rules, bayes (default) or llm")
      ->check(CLI::IsMember({"static", "sumo-rerouting", "argmin", "rules", "bayes", "llm"}));
  app.add_option("--llm-url", o.llm_url,
                 "the OpenAI-compatible server of --policy llm (default http://127.0.0.1:8080/v1; "
                 "key from $DYNROUTE_LLM_API_KEY)");
  app.add_option("--llm-model", o.llm_model, "the model name sent to it (default local)");
  app.add_option("--llm-timeout", o.llm_timeout, "s to wait for one reply (default 30)")
      ->check(CLI::PositiveNumber);
  app.add_option("--llm-deadline", o.llm_deadline,
                 "s a batch of decisions waits for its replies; late ones fall back (default 30)")
      ->check(CLI::PositiveNumber);
  app.add_option("--llm-concurrency", o.llm_concurrency, "requests in flight (default 4)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{256}));
  app.add_option("--export-sft", o.export_sft,
                 "write the decisions as fine-tuning data: FILE.json -> FILE.alpaca.json, "
                 "FILE.sharegpt.json and dataset_info.json beside them");
  app.add_option("--rerouting-period", o.rerouting_period,
                 "s between reroutes of SUMO's device (sumo-rerouting; default 60)")
      ->check(CLI::PositiveNumber);
  app.add_option("--penetration", o.penetration, "share of controlled vehicles (default 0.3)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", o.seed, "seed of the controlled vehicles and of SUMO (default 1)");
  app.add_option(
         "--end", o.end,
         "stop at this simulated time, s (default: the configuration's end + 1800 s, else once "
         "every vehicle arrived, at most a day)")
      ->check(CLI::PositiveNumber);
  app.add_option("--coordination", o.coordination, "on or off (default off)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--threads", o.threads, "threads per batch of decisions (default 1)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{64}));
  app.add_option("--signal-lookahead", o.signal_lookahead,
                 "s ahead within which candidates wait as the signal plans say (default 90)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--decision-distance", o.decision_distance,
                 "m before the end of its edge at which a vehicle decides (default 60)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--request", o.request,
                 "FROM_EDGE:TO_EDGE:SHARE: that share of the vehicles (drawn with the seed, "
                 "always controlled) keep their departure time and travel FROM to TO");
  app.add_option("--demand-until", o.demand_until,
                 "leave out the vehicles departing at or after this time, s (the run goes on "
                 "until the others arrive)")
      ->check(CLI::PositiveNumber);
  app.add_option("--sumo-arg", o.sumo_args,
                 "pass this on to SUMO (repeat it: --sumo-arg=--vehroute-output --sumo-arg=r.xml)")
      ->allow_extra_args(false);
  app.add_option("--alternatives", o.alternatives, "candidates per decision, k (default 3)")
      ->check(CLI::Range(std::size_t{2}, std::size_t{16}));
  app.add_option(
         "--horizon", o.horizon,
         "s of free-flow driving along the plan that candidates cover, 0: all (default 300)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o.out, "output directory (default dynroute-sumo-out)");
  app.add_flag("--traci", o.traci, "connect through libtraci (TCP) instead of libsumo");
}

}  // namespace

int main(int argc, char** argv) {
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
  try {
    app.parse(argc, argv);
    if (!compare->parsed() && o.sumocfg.empty() && o.scenario.empty()) {
      throw CLI::RequiredError("--sumocfg or --scenario");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (compare->parsed()) return compare_runs(compare_dirs, chart);
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "dynroute-sumo: " << e.what() << "\n";
    return 2;
  }
}
