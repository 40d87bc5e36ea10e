// dynroute-queue-sim: the queue simulator on a SUMO net and its demand, as a TrafficSimulator,
// with a share of the vehicles routed by the navigator.
//
//   dynroute-queue-sim --net grid4x4.net.xml --routes grid4x4_1.rou.xml --policy bayes
//                      --penetration 0.3 --seed 1 [--coordination on|off] [--threads T]
//                      [--duration S] [--out DIR]
//
// The controlled vehicles are drawn with the seed (each with probability --penetration, in file
// order), the same for every policy; `none` leaves them alone. --coordination on books every route
// the navigator sets in its ledger, so later decisions see the load (navigate/coordination.hpp);
// --threads sets the navigator's threads per batch (the results do not depend on it). Prints, for
// all, controlled and uncontrolled vehicles: count, arrived, mean travel time (arrival - planned
// departure), time loss (time on the road - free-flow time of the edges driven), reroutes,
// teleports. With --out DIR writes DIR/metrics.json and DIR/decisions.jsonl. Exit status: 0 on
// success, 2 for bad arguments or unreadable input.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <unordered_set>

#include "common/cli_main.hpp"
#include "common/group_metrics.hpp"
#include "common/navigation_report.hpp"
#include "common/policies.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "dynroute/navigate/navigator.hpp"
#include "dynroute/sim/queue_simulator.hpp"

namespace {

struct Options {
  std::string net, routes, out;
  std::string policy = "bayes";
  std::string coordination = "off";
  std::size_t threads = 1;
  double penetration = 0.3;
  std::uint64_t seed = 1;
  double duration = 4 * 3600;  // s after the first departure: stop then even if vehicles drive
};

using driver_kit::GroupMetrics;

// The metrics of the trips `in_group` selects.
template <class In>
GroupMetrics summarise(const std::vector<dynroute::sim::TripRecord>& trips, const In& in_group) {
  GroupMetrics g;
  g.teleports = 0;
  for (const auto& t : trips) {
    if (!in_group(t.id)) continue;
    ++g.count;
    *g.teleports += t.teleports;
    g.reroutes += t.reroutes;
    if (t.arrived < 0) continue;
    ++g.arrived;
    g.travel_time += t.arrived - t.depart;
    g.duration += t.arrived - t.inserted;
    g.time_loss += (t.arrived - t.inserted) - t.free_flow_time;
    g.route_length += t.route_length;
  }
  g.average();
  return g;
}

struct Run {
  dynroute::sim::QueueSimulator sim;
  dynroute::navigate::NavigatorStats stats;
  std::vector<nlohmann::json> decisions;
  std::vector<dynroute::navigate::VehicleError> errors;
  double wall_s = 0;
};

dynroute::navigate::NavigatorOptions navigator_options(const Options& o) {
  dynroute::navigate::NavigatorOptions n;
  n.threads = o.threads;
  n.coordination.enabled = o.coordination == "on";
  return n;
}

// Steps the simulator to the end, the navigator deciding for the controlled vehicles.
template <class Policy>
void drive(const dynroute::road::RoadNetwork& net, const dynroute::road::TurnGraph& tg, Run& run,
           const std::unordered_set<std::string>& controlled, Policy* policy,
           const dynroute::navigate::NavigatorOptions& options, double end) {
  using Nav = dynroute::navigate::Navigator<dynroute::sim::QueueSimulator, Policy>;
  std::optional<Nav> nav;
  if (policy != nullptr) {
    nav.emplace(net, tg, run.sim, *policy, options,
                [&](const dynroute::navigate::DecisionRecord& r) {
                  run.decisions.push_back(driver_kit::decision_json(r));
                });
  }
  double next_report = run.sim.time() + 600;
  while (!run.sim.finished() && run.sim.time() < end) {
    run.sim.step();
    if (nav)
      driver_kit::control_and_update(
          *nav, run.sim.departed(), [&](const std::string& v) { return controlled.count(v) != 0; });
    if (run.sim.time() >= next_report) {
      std::fprintf(stderr, "dynroute-queue-sim: t = %.0f s, %zu running\n", run.sim.time(),
                   run.sim.running());
      next_report += 600;
    }
  }
  if (nav) {
    run.stats = nav->stats();
    run.errors = nav->errors();
  }
}

void print_row(const char* name, const GroupMetrics& g) {
  std::printf("%-13s %7zu %8zu %14.1f %12.1f %9ld %10ld\n", name, g.count, g.arrived, g.travel_time,
              g.time_loss, g.reroutes, g.teleports.value_or(0));
}

void write_outputs(const Options& o, const Run& r, const GroupMetrics& all, const GroupMetrics& in,
                   const GroupMetrics& out) {
  std::filesystem::create_directories(o.out);
  const nlohmann::json metrics = {{"policy", o.policy},
                                  {"coordination", o.coordination},
                                  {"penetration", o.penetration},
                                  {"seed", o.seed},
                                  {"end", r.sim.time()},
                                  {"rejected", r.sim.rejected().size()},
                                  {"groups",
                                   {{"all", group_json(all)},
                                    {"controlled", group_json(in)},
                                    {"uncontrolled", group_json(out)}}},
                                  {"decisions", driver_kit::decisions_json(r.stats)},
                                  {"released", driver_kit::released_json(r.stats, r.errors)},
                                  {"timing", {{"wall_s", r.wall_s}, {"threads", o.threads}}}};
  std::ofstream(std::filesystem::path(o.out) / "metrics.json") << metrics.dump(2) << "\n";
  std::ofstream log(std::filesystem::path(o.out) / "decisions.jsonl");
  for (const auto& d : r.decisions) log << d.dump() << "\n";
}

int run(const Options& o) {
  const dynroute::road::RoadNetwork net = dynroute::io::read_sumo_net(o.net);
  const dynroute::road::TurnGraph tg = dynroute::road::build_turn_graph(net);
  const auto demand = dynroute::io::read_sumo_routes(o.routes, net);
  std::vector<std::string> ids;
  for (const auto& d : demand) ids.push_back(d.id);
  const auto controlled = driver_kit::draw_controlled(ids, o.penetration, o.seed);
  Run r{dynroute::sim::QueueSimulator(net, tg, demand), {}, {}, {}, 0};
  const double end = r.sim.time() + o.duration;
  const auto options = navigator_options(o);
  const auto started = std::chrono::steady_clock::now();
  const auto drive_with = [&](auto& policy) {
    drive(net, tg, r, controlled, &policy, options, end);
  };
  if (!driver_kit::with_library_policy(o.policy, drive_with)) {
    drive<dynroute::decision::ArgminPolicy>(net, tg, r, controlled, nullptr, options, end);
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto is_controlled = [&](const std::string& id) { return controlled.count(id) != 0; };
  const GroupMetrics all = summarise(r.sim.trips(), [](const std::string&) { return true; });
  const GroupMetrics in = summarise(r.sim.trips(), is_controlled);
  const GroupMetrics out =
      summarise(r.sim.trips(), [&](const std::string& id) { return !is_controlled(id); });
  std::printf("policy %s, coordination %s, penetration %.2f, seed %llu\n", o.policy.c_str(),
              o.coordination.c_str(), o.penetration, static_cast<unsigned long long>(o.seed));
  std::printf("%-13s %7s %8s %14s %12s %9s %10s\n", "group", "count", "arrived", "travel time s",
              "time loss s", "reroutes", "teleports");
  print_row("all", all);
  print_row("controlled", in);
  print_row("uncontrolled", out);
  std::printf(
      "decisions %zu (applied %zu, refused %zu), single routes %zu, vanished %zu; junctions "
      "passed undecided: %zu with one way on, %zu with nothing new\n",
      r.stats.decisions, r.stats.applied, r.stats.refused, r.stats.single_route, r.stats.vanished,
      r.stats.one_way_on, r.stats.unchanged);
  for (const auto& e : r.errors) {
    std::fprintf(stderr, "dynroute-queue-sim: vehicle '%s' at %.0f s: %s\n", e.vehicle.c_str(),
                 e.time, e.message.c_str());
  }
  if (!r.sim.rejected().empty()) {
    std::printf("%zu vehicles not inserted (their route is not drivable by cars), e.g. '%s'\n",
                r.sim.rejected().size(), r.sim.rejected().front().c_str());
  }
  if (!o.out.empty()) write_outputs(o, r, all, in, out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynroute-queue-sim: a mesoscopic queue simulator on a SUMO net"};
  Options o;
  app.add_option("--net", o.net, "the SUMO network (.net.xml, .net.xml.gz)")->required();
  app.add_option("--routes", o.routes, "its demand (.rou.xml: vehicles, routes, trips)")
      ->required();
  app.add_option("--duration", o.duration,
                 "stop this long after the first departure, s (default 14400)")
      ->check(driver_kit::positive());
  std::vector<std::string> policies = {"none"};
  for (std::string_view p : driver_kit::library_policies) policies.emplace_back(p);
  app.add_option("--policy", o.policy,
                 driver_kit::policy_list("none", "bayes") + " (default bayes)")
      ->check(CLI::IsMember(policies));
  app.add_option("--penetration", o.penetration, "share of controlled vehicles (default 0.3)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", o.seed, "seed of the controlled vehicles (default 1)");
  app.add_option("--coordination", o.coordination,
                 "on: later decisions see the load of the routes set before (default off)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--threads", o.threads, "threads per batch of decisions (default 1)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{64}));
  app.add_option("--out", o.out, "write DIR/metrics.json and DIR/decisions.jsonl");
  return driver_kit::cli_main(
      app, argc, argv, "dynroute-queue-sim", [] {}, [&] { return run(o); });
}
