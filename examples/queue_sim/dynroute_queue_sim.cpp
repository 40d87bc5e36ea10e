// dynroute-queue-sim: the queue simulator on a SUMO net and its demand, as a TrafficSimulator.
//
//   dynroute-queue-sim --net grid4x4.net.xml --routes grid4x4_1.rou.xml [--duration S] [--out DIR]
//
// Prints, for all vehicles: count, arrived, mean travel time (arrival - planned departure), time
// loss (travel time on the road - free-flow time of the edges driven), teleports. With --out DIR
// writes DIR/metrics.json. Exit status: 0 on success, 2 for bad arguments or unreadable input.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"
#include "queue_sim/queue_sim.hpp"

namespace {

struct Options {
  std::string net, routes, out;
  double duration = 4 * 3600;  // s after the first departure: stop then even if vehicles drive
};

struct GroupMetrics {
  std::size_t count = 0, arrived = 0;
  double travel_time = 0, time_loss = 0, route_length = 0;
  int teleports = 0, reroutes = 0;
};

GroupMetrics summarise(const std::vector<queue_sim::TripRecord>& trips) {
  GroupMetrics g;
  for (const auto& t : trips) {
    ++g.count;
    g.teleports += t.teleports;
    g.reroutes += t.reroutes;
    if (t.arrived < 0) continue;
    ++g.arrived;
    g.travel_time += t.arrived - t.depart;
    g.time_loss += (t.arrived - t.inserted) - t.free_flow_time;
    g.route_length += t.route_length;
  }
  if (g.arrived > 0) {
    const double n = static_cast<double>(g.arrived);
    g.travel_time /= n, g.time_loss /= n, g.route_length /= n;
  }
  return g;
}

nlohmann::json group_json(const GroupMetrics& g) {
  return {
      {"count", g.count},         {"arrived", g.arrived},           {"travel_time", g.travel_time},
      {"time_loss", g.time_loss}, {"route_length", g.route_length}, {"reroutes", g.reroutes},
      {"teleports", g.teleports}};
}

int run(const Options& o) {
  const dynroute::road::RoadNetwork net = dynroute::io::read_sumo_net(o.net);
  const dynroute::road::TurnGraph tg = dynroute::road::build_turn_graph(net);
  const auto demand = dynroute::io::read_sumo_routes(o.routes, net);
  queue_sim::QueueSimulator sim(net, tg, demand);
  const double end = sim.time() + o.duration;
  double next_report = sim.time() + 600;
  while (!sim.finished() && sim.time() < end) {
    sim.step();
    if (sim.time() >= next_report) {
      std::fprintf(stderr, "dynroute-queue-sim: t = %.0f s, %zu running\n", sim.time(),
                   sim.running());
      next_report += 600;
    }
  }
  const GroupMetrics all = summarise(sim.trips());
  std::printf("%-8s %8s %8s %14s %12s %10s\n", "group", "count", "arrived", "travel time s",
              "time loss s", "teleports");
  std::printf("%-8s %8zu %8zu %14.1f %12.1f %10d\n", "all", all.count, all.arrived, all.travel_time,
              all.time_loss, all.teleports);
  if (!sim.rejected().empty()) {
    std::printf("%zu vehicles not inserted (their route is not drivable by cars), e.g. '%s'\n",
                sim.rejected().size(), sim.rejected().front().c_str());
  }
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    const nlohmann::json metrics = {{"policy", "none"},
                                    {"end", sim.time()},
                                    {"rejected", sim.rejected().size()},
                                    {"groups", {{"all", group_json(all)}}}};
    std::ofstream(std::filesystem::path(o.out) / "metrics.json") << metrics.dump(2) << "\n";
  }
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
      ->check(CLI::PositiveNumber);
  app.add_option("--out", o.out, "write DIR/metrics.json");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "dynroute-queue-sim: " << e.what() << "\n";
    return 2;
  }
}
