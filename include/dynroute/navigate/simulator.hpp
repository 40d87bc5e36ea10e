// TrafficSimulator: the smallest surface a simulator offers so that the navigator can route its
// vehicles. SUMO (examples/sumo, through libsumo or libtraci) and the queue simulator
// (dynroute/sim/queue_simulator.hpp) are two; a user's own simulator is a third.
//
// Contract
//   Ids: vehicles are named by the simulator's strings (what its logs and outputs say); edges and
//   turns by the turn graph's NodeId and ArcId (road/turn_graph.hpp), so routes are node paths.
//   A TrafficSimulator S, with `const S& view` and `S& sim`, offers:
//     view.time(), view.step_length()   seconds;
//     view.departed(), view.arrived(), view.vanished()
//                                       the vehicles that entered, reached their destination,
//                                       or left otherwise (teleported away, removed) in the
//                                       last step, as a range of strings;
//     view.position(vehicle)            std::optional<VehiclePosition>: where it is now (edge,
//                                       distance to its end, route, route index and, if the
//                                       simulator has lanes, the lane's index as its net counts
//                                       them, SUMO's `index`: 0 is the rightmost, sidewalks
//                                       included), or nothing if the simulator no longer knows it;
//     view.observe(edge)                traffic::EdgeObservation of the edge over the latest
//                                       completed observation interval (negative: not known);
//     view.signal_wait(turn)            std::optional<double>: seconds until the turn may pass
//                                       (0 if it may now), nothing if it is not signalised or
//                                       the simulator does not know;
//     sim.set_route(vehicle, route)     bool: whether the simulator took the route (the vehicle's
//                                       current edge first, then every edge it will drive).
//   The simulator's own loop (stepping) stays the caller's.
//   A TurnObservingSimulator also offers
//     view.observe_turn(turn)           std::optional<double>: over the same interval, the seconds
//                                       a vehicle bound for this turn waits on the turn's
//                                       from-edge beyond what the edge's vehicles wait on average
//                                       (a queue in the lanes that lead into the turn; negative:
//                                       less); nothing where its lanes are not turn-specific.
//   The navigator folds it into TravelTimeModel::turn_queue; without it turn queues stay 0.
//   Checked: at compile time, by the concept (a type that lacks a member names it in the error).
#pragma once

#include <concepts>
#include <cstdint>
#include <optional>
#include <ranges>
#include <span>
#include <string>
#include <vector>

#include "dynroute/core/ids.hpp"
#include "dynroute/traffic/observation.hpp"

namespace dynroute::navigate {

// Where a vehicle is.
struct VehiclePosition {
  NodeId edge;                  // its edge; invalid while it is inside a junction
  double distance_left = 0;     // m to the end of that edge
  std::vector<NodeId> route;    // the route it follows, from its departure edge
  std::size_t route_index = 0;  // the position of `edge` in `route`
  std::optional<std::uint32_t> lane = std::nullopt;  // its lane's index on `edge` (0: rightmost)
  NodeId destination() const { return route.empty() ? NodeId::invalid() : route.back(); }
};

namespace detail {

template <class R>
concept VehicleNames =
    std::ranges::input_range<R> && std::convertible_to < std::ranges::range_reference_t<R>,
const std::string& > ;

}  // namespace detail

template <class S>
concept TrafficSimulator = requires(S& sim, const S& view, const std::string& vehicle,
                                    std::span<const NodeId> route, NodeId edge, ArcId turn) {
  { view.time() } -> std::convertible_to<double>;
  { view.step_length() } -> std::convertible_to<double>;
  { view.departed() } -> detail::VehicleNames;
  { view.arrived() } -> detail::VehicleNames;
  { view.vanished() } -> detail::VehicleNames;
  { view.position(vehicle) } -> std::same_as<std::optional<VehiclePosition>>;
  { view.observe(edge) } -> std::same_as<traffic::EdgeObservation>;
  { view.signal_wait(turn) } -> std::same_as<std::optional<double>>;
  { sim.set_route(vehicle, route) } -> std::same_as<bool>;
};

template <class S>
concept TurnObservingSimulator = TrafficSimulator<S> && requires(const S& view, ArcId turn) {
  { view.observe_turn(turn) } -> std::same_as<std::optional<double>>;
};

}  // namespace dynroute::navigate
