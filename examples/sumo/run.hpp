// A dynroute-sumo run without its loop: the scenario, the net, the demand rewrite and the SUMO
// command line before (prepare_run), the table and metrics.json after (report_run). The tool
// drives the loop with drive(); the Python binding lets its user's TraCI loop drive it.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "sumo/compare.hpp"
#include "sumo/driver.hpp"
#include "sumo/options.hpp"
#include "sumo/request.hpp"
#include "sumo/scenario.hpp"
#include "sumo/teleport_log.hpp"
#include "sumo/tripinfo.hpp"

namespace sumo_driver {

namespace fs = std::filesystem;

inline Scenario load_scenario(const Options& o) {
  Scenario s = o.sumocfg.empty() ? generate_manhattan(fs::path(o.out) / "scenario", 42)
                                 : read_sumocfg(o.sumocfg);
  s.end = std::min(s.end, o.demand_until);
  return s;
}

inline std::string joined(const std::vector<std::string>& ids) {
  std::string out;
  for (const auto& id : ids) {
    if (!out.empty()) out += ',';
    out += id;
  }
  return out;
}

// When the run stops: --end, else the configuration's end plus half an hour for the vehicles
// still driving then (later departures are inserted but counted in no group), else a day.
inline double end_of(const Options& o, const Scenario& s) {
  if (o.end > 0) return o.end;
  return std::isfinite(s.end) ? s.end + 1800 : s.begin + 86400;
}

// The value of a SUMO option the user passed with --sumo-arg, if any ("--option value" or
// "--option=value").
inline std::optional<std::string> users_sumo_option(const Options& o, const std::string& option) {
  for (std::size_t i = 0; i < o.sumo_args.size(); ++i) {
    const std::string& arg = o.sumo_args[i];
    if (arg == option && i + 1 < o.sumo_args.size()) return o.sumo_args[i + 1];
    if (arg.rfind(option + "=", 0) == 0) return arg.substr(option.size() + 1);
  }
  return std::nullopt;
}

// The file the user asked SUMO to write its warnings and errors to (--error-log), if any.
inline std::optional<std::string> users_error_log(const Options& o) {
  return users_sumo_option(o, "--error-log");
}

// Where SUMO writes its warnings, and so the teleports' causes: the user's file, else
// DIR/sumo-warnings.log.
inline std::string error_log(const Options& o) {
  return users_error_log(o).value_or((fs::path(o.out) / "sumo-warnings.log").string());
}

// Where SUMO writes each vehicle's last route with the time it left each edge (vehroutes.xml;
// `dynroute-sumo compare A B --map` draws the differences in the time spent on each edge): the
// user's --vehroute-output, else DIR/vehroutes.xml. (Not SUMO's edgedata: with it, Debian's SUMO
// 1.15 stopped on an assertion in MSMeanData for a rerouted vehicle in Ingolstadt21.)
inline std::string vehroutes_file(const Options& o) {
  return users_sumo_option(o, "--vehroute-output")
      .value_or((fs::path(o.out) / "vehroutes.xml").string());
}

inline std::vector<std::string> sumo_command(const Options& o, const Scenario& s) {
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
  if (!users_error_log(o)) cmd.insert(cmd.end(), {"--error-log", error_log(o)});
  if (!users_sumo_option(o, "--vehroute-output")) {  // (the user's own file is left as asked)
    cmd.insert(cmd.end(), {"--vehroute-output", vehroutes_file(o)});
    for (const char* option : {"--vehroute-output.exit-times", "--vehroute-output.last-route",
                               "--vehroute-output.write-unfinished"}) {
      if (!users_sumo_option(o, option)) cmd.insert(cmd.end(), {option, "true"});
    }
  }
  if (s.routes_on_command_line) {  // (a rewritten demand overrides the configuration's)
    std::vector<std::string> routes;
    for (const fs::path& file : s.routes) routes.push_back(file.string());
    cmd.insert(cmd.end(), {"--route-files", joined(routes)});
  }
  cmd.insert(cmd.end(), o.sumo_args.begin(), o.sumo_args.end());
  return cmd;
}

// "teleports of controlled: jam 18, yield 34, wrong_lane 15", for a group that had any.
inline void print_teleport_causes(const std::string& group, const GroupMetrics& g) {
  if (!g.teleports_by_cause || g.teleports.value_or(0) == 0) return;
  std::string line;
  for (const auto& [cause, n] : *g.teleports_by_cause) {
    if (n > 0) line += (line.empty() ? "" : ", ") + cause + " " + std::to_string(n);
  }
  std::printf("teleports of %s: %s\n", group.c_str(), line.empty() ? "none logged" : line.c_str());
}

inline void print_table(const Options& o,
                        const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  std::printf("policy %s, coordination %s, penetration %.2f, seed %llu\n", o.policy.c_str(),
              o.coordination.c_str(), o.penetration, static_cast<unsigned long long>(o.seed));
  std::printf("%-13s %6s %8s %8s %9s %9s %9s %10s %10s %9s %9s\n", "group", "count", "arrived",
              "uninsert", "travel s", "duration", "waiting", "time loss", "route m", "reroutes",
              "teleports");
  for (const auto& [name, g] : rows) {
    std::printf("%-13s %6zu %8zu %8zu %9.1f %9.1f %9.1f %10.1f %10.1f %9ld %9ld\n", name.c_str(),
                g.count, g.arrived, g.waiting_to_insert.value_or(0), g.travel_time, g.duration,
                g.waiting_time.value_or(0), g.time_loss, g.route_length, g.reroutes,
                g.teleports.value_or(0));
  }
  for (const auto& [name, g] : rows) print_teleport_causes(name, g);
}

// Where a run's figures come from, for metrics.json: the dynroute commit and the connection to
// SUMO (libsumo, libtraci, or the Python binding over the user's module).
struct Provenance {
  std::string commit;
  std::string backend;
  std::string net = {};  // the net file the run read (report_run fills it in)
};

inline nlohmann::json metrics_json(const Options& o, const Provenance& from, const DriveResult& r,
                                   const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  nlohmann::json groups;
  for (const auto& [name, g] : rows) groups[name] = group_json(g);
  return {
      {"provenance",
       {{"dynroute_commit", from.commit},
        {"sumo_version", r.sumo_version},
        {"command", o.command},
        {"net", from.net},
        {"vehroutes", vehroutes_file(o)}}},
      {"policy", o.policy},
      {"request", o.request.empty() ? nlohmann::json() : nlohmann::json(o.request)},
      {"coordination", o.coordination},
      {"penetration", o.penetration},
      {"seed", o.seed},
      {"rerouting_period", o.rerouting_period},
      {"complete", r.complete},
      {"end", r.end_time},
      {"groups", groups},
      {"decisions", driver_kit::decisions_json(r.stats)},
      {"released", driver_kit::released_json(r.stats, r.errors)},
      {"outcomes", navigated(o.policy) ? driver_kit::outcomes_json(r.outcomes) : nlohmann::json()},
      {"llm", r.llm},
      {"python_policy", r.python_policy},
      {"sft", o.export_sft.empty()
                  ? nlohmann::json()
                  : nlohmann::json{{"file", o.export_sft}, {"records", r.sft.size()}}},
      {"timing",
       {{"wall_s", r.wall_s},
        {"llm_latency_ms", driver_kit::percentiles(r.llm_latency_ms)},
        {"sumo_steps_s", r.step_s - r.observe_s},
        {"observe_s", r.observe_s},
        {"navigator_s", r.navigator_s},
        {"record_s", r.record_s},
        {"navigator_step_us", driver_kit::percentiles(r.update_us)},
        {"threads", o.threads},
        {"backend", from.backend},
        {"latency_us", driver_kit::percentiles(r.latency_us)},
        {"samples", r.samples}}}};
}

// The requested vehicles (--request). The demand is read only to rewrite it (--request or
// --demand-until).
struct Demand {
  std::unordered_set<std::string> requested;
};

inline Demand prepare_demand(const Options& o, Scenario& scenario,
                             const dynroute::road::RoadNetwork& net) {
  Demand d;
  if (o.request.empty() && !std::isfinite(o.demand_until)) return d;
  if (scenario.routes.empty()) {
    throw dynroute::Error("--request and --demand-until rewrite the route files, and " + o.sumocfg +
                          " names none (<route-files value=...>)");
  }
  std::vector<std::string> files;
  for (const fs::path& file : scenario.additional) files.push_back(file.string());
  for (const fs::path& file : scenario.routes) files.push_back(file.string());
  std::vector<std::string> ids;
  for (const auto& v : dynroute::io::read_sumo_demand(files, net)) {
    if (v.depart >= scenario.begin && v.depart < scenario.end) ids.push_back(v.id);
  }
  DemandRewrite rewrite;
  rewrite.until = o.demand_until;
  if (!o.request.empty()) {
    rewrite.request = parse_request(o.request, net);
    rewrite.requested = draw_requested(ids, rewrite.request.share, o.seed);
    d.requested = rewrite.requested;
  }
  scenario.routes = rewrite_demand(scenario.routes, rewrite, fs::path(o.out) / "scenario");
  scenario.routes_on_command_line = true;
  return d;
}

// The groups' vehicles from the run: every vehicle SUMO inserted whose planned departure
// (tripinfo's depart less its departDelay; the insertion time for a trip SUMO did not write) lies
// in the time window (later ones are in no group), and every one SUMO still held for insertion
// at the end; the controlled ones as the driver took them.
struct Groups {
  std::vector<std::string> all, controlled, uncontrolled, requested;
  std::size_t waiting_all = 0, waiting_controlled = 0, waiting_requested = 0;
};

inline Groups make_groups(const Scenario& s, const std::unordered_map<std::string, Trip>& trips,
                          const DriveResult& r, const Demand& demand) {
  Groups g;
  const std::unordered_set<std::string> controlled(r.controlled.begin(), r.controlled.end());
  for (const auto& [id, inserted] : r.departures) {
    const auto trip = trips.find(id);
    const double planned =
        trip == trips.end() ? inserted : trip->second.depart - trip->second.depart_delay;
    if (planned < s.begin || planned >= s.end) continue;
    g.all.push_back(id);
    (controlled.count(id) ? g.controlled : g.uncontrolled).push_back(id);
    if (demand.requested.count(id)) g.requested.push_back(id);
  }
  for (auto* group : {&g.all, &g.controlled, &g.uncontrolled, &g.requested}) {
    std::sort(group->begin(), group->end());
  }
  for (const std::string& id : r.pending) {
    ++g.waiting_all;
    g.waiting_controlled += r.pending_controlled.count(id);
    g.waiting_requested += demand.requested.count(id);
  }
  return g;
}

// What the driver and the navigator are told.
inline DriveOptions drive_options(const Options& o, const Scenario& scenario,
                                  const Demand& demand) {
  DriveOptions d;
  d.sumo_command = sumo_command(o, scenario);
  d.policy = o.policy;
  d.control.penetration = o.penetration;
  d.control.seed = o.seed;
  d.control.requested = demand.requested;
  d.end = end_of(o, scenario);
  if (o.policy == "sumo-rerouting") d.rerouting_period = o.rerouting_period;
  d.navigator.threads = o.threads;
  d.navigator.signal_lookahead = o.signal_lookahead;
  d.navigator.earliest_way = o.earliest_way == "on";
  d.navigator.signal_arrival_spread = o.signal_arrival_spread;
  d.navigator.decision_distance = o.decision_distance;
  d.navigator.redecide_unchanged = o.redecide_unchanged;
  d.navigator.max_speed_factor = o.max_speed_factor;
  d.navigator.k = o.alternatives;
  d.navigator.horizon = o.horizon;
  d.navigator.hold_gain = o.hold_gain;
  d.navigator.hold_share = o.hold_share;
  d.navigator.saturation = o.saturation;
  d.navigator.loops = dynroute::navigate::loops_from_name(o.loops);
  d.navigator.keep_turn_occupancy = o.keep_turn_occupancy;
  d.sample_period = o.sample_period;
  d.decisions_path = (fs::path(o.out) / "decisions.jsonl").string();
  d.outcomes_path = (fs::path(o.out) / "outcomes.jsonl").string();
  d.navigator.coordination.enabled = o.coordination == "on";
  d.navigator.coordination.externality = o.coordination_externality;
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
inline void report_llm(const Options& o, const DriveResult& r) {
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
inline void report(const Options& o, const Provenance& from, const DriveResult& r,
                   const std::vector<std::pair<std::string, GroupMetrics>>& rows) {
  print_table(o, rows);
  std::printf(
      "decisions %zu (applied %zu, refused by SUMO %zu, held %zu), single routes %zu; junctions "
      "passed undecided: %zu with one way on, %zu with nothing new\n",
      r.stats.decisions, r.stats.applied, r.refused_routes, r.stats.held, r.stats.single_route,
      r.stats.one_way_on, r.stats.unchanged);
  for (const auto& e : r.errors) {
    std::fprintf(stderr, "dynroute-sumo: vehicle '%s' at %.0f s: %s\n", e.vehicle.c_str(), e.time,
                 e.message.c_str());
  }
  std::ofstream(fs::path(o.out) / "metrics.json") << metrics_json(o, from, r, rows).dump(2) << "\n";
  if (!o.export_sft.empty()) {
    r.sft.write(o.export_sft);
    std::printf("fine-tuning records: %zu in %s (alpaca, sharegpt, dataset_info.json)\n",
                r.sft.size(), o.export_sft.c_str());
  }
  if (!r.llm.is_null()) report_llm(o, r);
}

// What a run needs before its loop. Held by pointer: the loop keeps references into it.
struct PreparedRun {
  Options options;
  Scenario scenario;
  dynroute::road::RoadNetwork net;
  dynroute::road::TurnGraph tg;
  Demand demand;
  DriveOptions drive;
};

// The scenario and net read, the output folder made (SUMO's old warnings removed), the demand
// rewritten if asked, the driver's options (the SUMO command line among them).
inline std::unique_ptr<PreparedRun> prepare_run(const Options& o) {
  auto p = std::make_unique<PreparedRun>();
  p->options = o;
  p->scenario = load_scenario(o);
  if (o.end > 0 && o.end <= p->scenario.begin) {  // SUMO would refuse to start
    throw dynroute::InvalidArgument("--end " + std::to_string(o.end) +
                                    " is not after the scenario's begin " +
                                    std::to_string(p->scenario.begin) +
                                    " (SUMO's time is absolute: the end is begin + the "
                                    "seconds to run)");
  }
  p->net = dynroute::io::read_sumo_net(p->scenario.net.string());
  p->tg = dynroute::road::build_turn_graph(p->net);
  fs::create_directories(o.out);
  if (!users_error_log(o)) fs::remove(error_log(o));  // (a run that fails to start reads none)
  p->demand = prepare_demand(o, p->scenario, p->net);
  p->drive = drive_options(o, p->scenario, p->demand);
  return p;
}

// The groups from SUMO's tripinfo output, the table, metrics.json and the rest; the tool's exit
// status (0, or 3 when the run stopped early).
inline int report_run(const PreparedRun& p, const Provenance& from, const DriveResult& r) {
  const Options& o = p.options;
  const auto trips = read_tripinfo((fs::path(o.out) / "tripinfo.xml").string(), !r.complete);
  const Groups g = make_groups(p.scenario, trips, r, p.demand);
  const auto causes = read_teleport_log(error_log(o));
  const auto group = [&](const auto& members, std::size_t waiting) {
    return summarise(trips, members, r.teleports, causes, waiting);
  };
  std::vector<std::pair<std::string, GroupMetrics>> rows = {
      {"all", group(g.all, g.waiting_all)},
      {"controlled", group(g.controlled, g.waiting_controlled)},
      {"uncontrolled", group(g.uncontrolled, g.waiting_all - g.waiting_controlled)}};
  if (!o.request.empty()) rows.emplace_back("requested", group(g.requested, g.waiting_requested));
  Provenance with_net = from;
  with_net.net = fs::absolute(p.scenario.net).string();
  report(o, with_net, r, rows);
  if (!r.complete) {
    std::fprintf(stderr,
                 "dynroute-sumo: the run stopped at %.0f s on an error of %s (metrics so far "
                 "written)\n",
                 r.end_time, r.failure.c_str());
    return 3;
  }
  return 0;
}

}  // namespace sumo_driver
