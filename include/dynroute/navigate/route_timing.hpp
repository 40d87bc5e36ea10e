// RouteTiming: when a vehicle following a route reaches each of its turns, at the current
// travel times, and what each signal on the way makes it wait.
//
// Contract
//   RouteTiming(net, tg, travel_times, signal_lookahead, arrival_spread) reads the travel times
//   as they are at each call (it holds a reference).
//   timeline(route, start): leaving route[0] at `start`, per turn route[i] -> route[i + 1]: the
//   signal wait and the time the vehicle enters route[i + 1]. Each turn costs its junction time
//   (a turn's queue counted with it), then its wait, then the next edge's time. A signal reached
//   within signal_lookahead seconds of `start` waits what its own plan gives around that moment:
//   the mean of planned_wait over five arrivals spread evenly within +- arrival_spread x the
//   time ahead (the arrival is a forecast, and a way timed to catch greens exactly is fragile;
//   0: the wait at the predicted arrival alone). Later signals, turns without a plan and phases
//   that never turn green wait the expected red wait.
//   step(turn, clock, start): one turn of such a timeline, reached at `clock`. Without a spread
//   FIFO (a later clock never leaves earlier) within the lookahead and beyond it, not across its
//   end; the spread, growing with the time ahead, can bend that slightly.
//   seconds_to_edge_end(at): the time to drive at's distance_left at the edge's current speed
//   (at least 0.1 m/s).
//   route_time(route): the sum of its turns' current travel times.
//   Checked (InvalidArgument): consecutive route edges without a turn between them (timeline).
//   Complexity: O(route) per call.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/navigate/simulator.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute::navigate {

// One turn taken at `clock` (the vehicle at the end of the turn's from-edge): its signal wait,
// when the vehicle enters the to-edge, and when it reaches that edge's end.
struct TurnStep {
  double wait, entry, leave;
};

// Per turn of a route: the signal wait, and the time the vehicle enters the next edge.
struct Timeline {
  std::vector<double> waits, entries;
};

class RouteTiming {
 public:
  RouteTiming(const road::RoadNetwork& net, const road::TurnGraph& tg,
              const traffic::TravelTimeModel& times, double signal_lookahead,
              double arrival_spread = 0)
      : net_(&net),
        tg_(&tg),
        times_(&times),
        lookahead_(signal_lookahead),
        spread_(arrival_spread) {}

  Timeline timeline(std::span<const NodeId> route, double start) const;
  // A turn reached at `clock` on a timeline that began at `start`, as timeline() takes it.
  TurnStep step(ArcId turn, double clock, double start) const;
  double planned_wait(ArcId turn, double arrival) const;
  double lookahead() const noexcept { return lookahead_; }
  // The mean of planned_wait over arrival - spread, arrival - spread / 2, ..., arrival + spread.
  double spread_wait(ArcId turn, double arrival, double spread) const;
  double seconds_to_edge_end(const VehiclePosition& at) const {
    const double speed = times_->length(at.edge) / times_->edge_time(at.edge);
    return at.distance_left / std::max(speed, 0.1);
  }
  double route_time(std::span<const NodeId> route) const {
    double seconds = 0;
    for (std::size_t i = 0; i + 1 < route.size(); ++i)
      seconds += (*times_)(tg_->turn(route[i], route[i + 1]));
    return seconds;
  }

 private:
  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  const traffic::TravelTimeModel* times_;
  double lookahead_;
  double spread_;  // of the arrivals at a signal, per second ahead
};

inline Timeline RouteTiming::timeline(std::span<const NodeId> route, double start) const {
  Timeline t;
  t.waits.reserve(route.size() - 1);
  t.entries.reserve(route.size() - 1);
  double clock = start;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const ArcId turn = tg_->turn(route[i], route[i + 1]);
    if (!turn.valid()) {
      throw InvalidArgument("Navigator: no turn from edge '" + tg_->sumo_id(*net_, route[i]) +
                            "' to edge '" + tg_->sumo_id(*net_, route[i + 1]) + "'");
    }
    const TurnStep step = this->step(turn, clock, start);
    t.waits.push_back(step.wait);
    t.entries.push_back(step.entry);
    clock = step.leave;
  }
  return t;
}

inline TurnStep RouteTiming::step(ArcId turn, double clock, double start) const {
  const double edge = times_->edge_time(tg_->graph.head(turn));
  const double expected_wait = times_->signal_wait(turn);
  const double junction = (*times_)(turn)-edge - expected_wait;
  const double ahead = clock - start;
  const double wait =
      ahead <= lookahead_ ? spread_wait(turn, clock, spread_ * ahead) : expected_wait;
  const double entry = clock + junction + wait;
  return {wait, entry, entry + edge};
}

inline double RouteTiming::spread_wait(ArcId turn, double arrival, double spread) const {
  if (!(spread > 0)) return planned_wait(turn, arrival);
  double sum = 0;
  for (const double at : {-1.0, -0.5, 0.0, 0.5, 1.0})
    sum += planned_wait(turn, arrival + at * spread);
  return sum / 5;
}

inline double RouteTiming::planned_wait(ArcId turn, double arrival) const {
  const road::Connection& c = net_->connections[tg_->connection[turn]];
  if (!c.traffic_light.valid()) return times_->signal_wait(turn);
  const road::TrafficLight& light = net_->traffic_lights[c.traffic_light];
  if (light.phases.empty()) return times_->signal_wait(turn);
  const double wait = light.wait_for_green(static_cast<std::size_t>(c.link_index), arrival);
  return std::isfinite(wait) ? wait : times_->signal_wait(turn);
}

}  // namespace dynroute::navigate
