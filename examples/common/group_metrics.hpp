// The per-group figures both drivers write in metrics.json ("groups": {"all", "controlled",
// "uncontrolled", ...}), with one set of keys: means over the group's arrived vehicles; count is
// every vehicle of the group in the demand. A figure the simulator does not give is null.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <string>

namespace driver_kit {

struct GroupMetrics {
  std::size_t count = 0, arrived = 0;
  double travel_time = 0;   // s, arrival - planned departure (duration + departure delay)
  double duration = 0;      // s, on the road: arrival - insertion
  double time_loss = 0;     // s, duration - free-flow time of the route driven
  double route_length = 0;  // m
  std::optional<double> waiting_time;  // s standing (SUMO's tripinfo; not the queue simulator)
  long reroutes = 0;                   // in all, arrived or not
  std::optional<long> teleports;       // in all, arrived or not
  // The same teleports by the simulator's reason for them (SUMO: jam, yield, wrong_lane, ...).
  std::optional<std::map<std::string, long>> teleports_by_cause;
  // Of count: not inserted when the run ended (SUMO; the queue simulator inserts every vehicle).
  std::optional<std::size_t> waiting_to_insert;

  // Turns the sums over the arrived vehicles into their means.
  void average() {
    if (arrived == 0) return;
    const double n = static_cast<double>(arrived);
    travel_time /= n, duration /= n, time_loss /= n, route_length /= n;
    if (waiting_time) *waiting_time /= n;
  }
};

inline nlohmann::json group_json(const GroupMetrics& g) {
  const auto or_null = [](const auto& value) {
    return value ? nlohmann::json(*value) : nlohmann::json();
  };
  return {{"count", g.count},
          {"arrived", g.arrived},
          {"travel_time", g.travel_time},
          {"duration", g.duration},
          {"time_loss", g.time_loss},
          {"route_length", g.route_length},
          {"waiting_time", or_null(g.waiting_time)},
          {"reroutes", g.reroutes},
          {"teleports", or_null(g.teleports)},
          {"teleports_by_cause", or_null(g.teleports_by_cause)},
          {"waiting_to_insert", or_null(g.waiting_to_insert)}};
}

}  // namespace driver_kit
