// Discharge capacity: how fast vehicles can leave each edge over its end junction, from its lanes,
// a saturation flow and the green shares of its signals. The turn-queue estimator turns halting
// vehicles into seconds with it, and the coordinator's ledger prices bookings against it.
//
// Contract
//   DischargeOptions: discharge_headway, the seconds of green per vehicle and lane (2 s is 1,800
//   vehicles an hour and lane, the usual saturation flow); min_green_share, the least green share
//   a lane is given (a lane whose turns are all but never green still discharges a little).
//   check(options, who): InvalidArgument naming `who` unless discharge_headway is finite and > 0
//   and 0 < min_green_share <= 1.
//   lane_green_share(net, tg, turn_lanes, edge, lane, options): the mean over the turns that
//   leave `edge` from `lane` (turn_lanes as road::turn_lanes gives it) of green / cycle of the
//   turn's signal, 1 for a turn without one; at least min_green_share; 1 for a lane that no turn
//   leaves from or past lane 63.
//   discharge_capacities(net, tg, options): per turn-graph node, vehicles per second: the sum
//   over the edge's lanes that a turn leaves from of green share / discharge_headway; an edge
//   none of whose lanes a turn leaves from (the end of the net) discharges all its lanes (at
//   least one) at 1 / discharge_headway.
//   turn_green_share(net, tg, turn): green / cycle of the turn's signal; 1 without a signal or
//   without a plan for its link.
//   Complexity: lane_green_share O(out-degree); discharge_capacities O(arcs + lanes x
//   out-degree).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"

namespace dynroute::traffic {

struct DischargeOptions {
  double discharge_headway = 2.0;  // s of green per discharged vehicle and lane
  double min_green_share = 0.1;    // a lane's green share is taken as at least this
};

inline void check(const DischargeOptions& o, const char* who) {
  if (!(o.discharge_headway > 0) || !std::isfinite(o.discharge_headway) ||
      !(o.min_green_share > 0) || o.min_green_share > 1) {
    throw InvalidArgument(std::string(who) + ": need discharge_headway > 0 (got " +
                          dynroute::detail::number_to_string(o.discharge_headway) +
                          ") and 0 < min_green_share <= 1 (got " +
                          dynroute::detail::number_to_string(o.min_green_share) + ")");
  }
}

// green / cycle of the turn's signal, 1 without one (or without a plan for its link).
inline double turn_green_share(const road::RoadNetwork& net, const road::TurnGraph& tg, ArcId a) {
  const road::Connection& c = net.connections[tg.connection[a]];
  if (!c.traffic_light.valid()) return 1.0;
  const road::TrafficLight& light = net.traffic_lights[c.traffic_light];
  const auto link = static_cast<std::size_t>(c.link_index);
  return light.cycle > 0 && link < light.green.size() ? light.green[link] / light.cycle : 1.0;
}

inline double lane_green_share(const road::RoadNetwork& net, const road::TurnGraph& tg,
                               const ArcArray<std::uint64_t>& turn_lanes, NodeId edge,
                               std::uint32_t lane, const DischargeOptions& o) {
  if (lane >= 64) return 1.0;
  double share = 0, turns = 0;
  for (ArcId a : tg.graph.out_arcs(edge)) {
    if ((turn_lanes[a] >> lane & 1u) == 0) continue;
    share += turn_green_share(net, tg, a);
    turns += 1;
  }
  return turns > 0 ? std::max(share / turns, o.min_green_share) : 1.0;
}

inline NodeArray<double> discharge_capacities(const road::RoadNetwork& net,
                                              const road::TurnGraph& tg,
                                              const DischargeOptions& o = {}) {
  check(o, "discharge_capacities");
  const ArcArray<std::uint64_t> turn_lanes = road::turn_lanes(net, tg);
  NodeArray<double> capacity(tg.graph.num_nodes(), 0.0);
  for (std::uint32_t i = 0; i < tg.graph.num_nodes(); ++i) {
    const NodeId v(i);
    std::uint64_t used = 0;
    for (ArcId a : tg.graph.out_arcs(v)) used |= turn_lanes[a];
    const std::uint32_t lanes = net.edges[tg.edge[v]].lane_count;
    double rate = 0;
    for (std::uint32_t lane = 0; lane < lanes && lane < 64; ++lane) {
      if (used >> lane & 1u) rate += lane_green_share(net, tg, turn_lanes, v, lane, o);
    }
    if (used == 0) rate = std::max<std::uint32_t>(1, lanes);
    capacity[v] = rate / o.discharge_headway;
  }
  return capacity;
}

}  // namespace dynroute::traffic
