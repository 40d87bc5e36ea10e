// RoadNetwork: what dynroute keeps of a SUMO network, as arrays by strong id. Pure data: no parser,
// no graph. io/sumo_net.hpp fills it; road/turn_graph.hpp builds the routing graph from it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"

namespace dynroute::road {

struct JunctionTag {};
struct EdgeTag {};
struct LaneTag {};
struct ConnectionTag {};
struct TrafficLightTag {};
using JunctionId = StrongId<JunctionTag>;
using EdgeId = StrongId<EdgeTag>;  // a normal (non-internal) SUMO edge
using LaneId = StrongId<LaneTag>;
using ConnectionId = StrongId<ConnectionTag>;
using TrafficLightId = StrongId<TrafficLightTag>;

// SUMO vehicle classes as a bit set (bit i = vehicle_class_names[i]).
using VehicleClasses = std::uint64_t;

inline constexpr std::array<std::string_view, 33> vehicle_class_names = {
    "ignoring",  "private",       "emergency",  "authority", "army",     "vip",      "pedestrian",
    "passenger", "hov",           "taxi",       "bus",       "coach",    "delivery", "truck",
    "trailer",   "motorcycle",    "moped",      "bicycle",   "evehicle", "tram",     "rail_urban",
    "rail",      "rail_electric", "rail_fast",  "ship",      "custom1",  "custom2",  "cable_car",
    "subway",    "aircraft",      "wheelchair", "scooter",   "drone"};

inline constexpr VehicleClasses all_vehicle_classes =
    (VehicleClasses(1) << vehicle_class_names.size()) - 1;

// The bit of a class name, or 0 if the name is unknown. Accepts SUMO's deprecated aliases.
constexpr VehicleClasses vehicle_class_bit(std::string_view name) noexcept {
  for (std::size_t i = 0; i < vehicle_class_names.size(); ++i) {
    if (vehicle_class_names[i] == name) return VehicleClasses(1) << i;
  }
  struct Alias {
    std::string_view from, to;
  };
  constexpr std::array<Alias, 9> aliases = {{{"public_emergency", "emergency"},
                                             {"public_authority", "authority"},
                                             {"public_army", "army"},
                                             {"public_transport", "bus"},
                                             {"transport", "truck"},
                                             {"lightrail", "rail_urban"},
                                             {"cityrail", "rail_urban"},
                                             {"rail_slow", "rail"},
                                             {"container", "ship"}}};
  for (const Alias& a : aliases) {
    if (a.from == name) return vehicle_class_bit(a.to);
  }
  return 0;
}

inline constexpr VehicleClasses passenger = vehicle_class_bit("passenger");

struct Junction {
  std::string id;
  std::string
      type;  // SUMO's junction type: priority, traffic_light, traffic_light_right_on_red, ...
  double x = 0;
  double y = 0;
};

// Whether SUMO runs a traffic light at the junction (traffic_light, traffic_light_right_on_red,
// traffic_light_unregulated).
inline bool is_signalised(const Junction& j) { return j.type.rfind("traffic_light", 0) == 0; }

struct Lane {
  std::string id;
  EdgeId edge;
  double length = 0;  // m
  double speed = 0;   // m/s, the lane's speed limit
  VehicleClasses allowed = all_vehicle_classes;
};

struct Edge {
  std::string id;
  std::string name;  // the street name, if the net has one
  JunctionId from;
  JunctionId to;
  LaneId first_lane;  // lanes are stored contiguously, index 0 (rightmost) first
  std::uint32_t lane_count = 0;
  int priority = 0;
};

struct SignalPhase {
  double duration = 0;  // s
  std::string state;    // one character per link index, as in SUMO (G, g, y, r, s, o, O, ...)
};

// A link may pass in a phase whose state for it is G, g, s, o or O.
inline bool passes(char link_state) noexcept {
  return link_state == 'G' || link_state == 'g' || link_state == 's' || link_state == 'o' ||
         link_state == 'O';
}

struct TrafficLight {
  std::string id;
  std::string program_id;
  std::string type;   // static, actuated, ...
  double cycle = 0;   // s, sum of the phase durations
  double offset = 0;  // s: the program is at its start at time -offset (SUMO's tlLogic offset)
  // Per link index: seconds of each cycle in which the link may pass (states G, g, s, o, O).
  std::vector<double> green;
  std::vector<SignalPhase> phases;  // the first program, in order

  // Whether link `link` may pass at time t (s), running the program as a fixed-time plan.
  bool green_at(std::size_t link, double t) const {
    const auto [phase, left] = phase_at(t);
    return passes(phases[phase].state[link]);
  }
  // Seconds from t until link `link` may pass (0 if it may now); infinity if it never may.
  double wait_for_green(std::size_t link, double t) const {
    auto [phase, waited] = phase_at(t);
    if (passes(phases[phase].state[link])) return 0;
    for (std::size_t step = 1; step <= phases.size(); ++step) {
      const SignalPhase& p = phases[(phase + step) % phases.size()];
      if (passes(p.state[link]) && p.duration > 0) return waited;
      waited += p.duration;
    }
    return INFINITY;
  }

 private:
  // The phase running at time t and the seconds left in it.
  std::pair<std::size_t, double> phase_at(double t) const {
    double into = std::fmod(t + offset, cycle);
    if (into < 0) into += cycle;
    std::size_t i = 0;
    while (i + 1 < phases.size() && into >= phases[i].duration) into -= phases[i++].duration;
    return {i, std::max(0.0, phases[i].duration - into)};
  }
};

struct Connection {
  EdgeId from;
  EdgeId to;
  std::uint32_t from_lane = 0;  // lane index on `from`
  std::uint32_t to_lane = 0;    // lane index on `to`
  // The internal lanes crossed between the two edges (SUMO's `via` chain): summed length, and
  // the time to drive them at their speed limits. Zero for nets built without internal links.
  double via_length = 0;
  double via_time = 0;
  TrafficLightId traffic_light;  // invalid if the link is not signalised
  std::int32_t link_index = -1;
  char direction = '?';  // s, l, r, t (turnaround), L, R (partial)
  char state = '?';      // the link's right-of-way state in the net (M, m, O, o, =, ...)
};

struct RoadNetwork {
  std::string source;  // where it was read from
  IdVector<JunctionId, Junction> junctions;
  IdVector<EdgeId, Edge> edges;
  IdVector<LaneId, Lane> lanes;
  IdVector<ConnectionId, Connection> connections;
  IdVector<TrafficLightId, TrafficLight> traffic_lights;

  std::unordered_map<std::string, EdgeId> edge_by_id;
  std::unordered_map<std::string, JunctionId> junction_by_id;
  std::unordered_map<std::string, TrafficLightId> traffic_light_by_id;

  EdgeId edge(const std::string& sumo_id) const {
    const auto it = edge_by_id.find(sumo_id);
    if (it == edge_by_id.end()) throw UnknownId("edge", sumo_id);
    return it->second;
  }
  JunctionId junction(const std::string& sumo_id) const {
    const auto it = junction_by_id.find(sumo_id);
    if (it == junction_by_id.end()) throw UnknownId("junction", sumo_id);
    return it->second;
  }

  const Lane& lane(EdgeId e, std::uint32_t index) const {
    return lanes[LaneId(edges[e].first_lane.value() + index)];
  }
  // True if some lane of the edge admits one of the classes.
  bool edge_allows(EdgeId e, VehicleClasses classes) const {
    for (std::uint32_t i = 0; i < edges[e].lane_count; ++i) {
      if ((lane(e, i).allowed & classes) != 0) return true;
    }
    return false;
  }
  // Length (m) and fastest lane speed (m/s) among the lanes that admit the classes.
  double edge_length(EdgeId e) const { return lane(e, 0).length; }
  double edge_speed(EdgeId e, VehicleClasses classes) const {
    double best = 0;
    for (std::uint32_t i = 0; i < edges[e].lane_count; ++i) {
      const Lane& l = lane(e, i);
      if ((l.allowed & classes) != 0 && l.speed > best) best = l.speed;
    }
    return best;
  }
};

}  // namespace dynroute::road
