// TrafficState: what the navigator knows of the traffic, and the clock of its observations.
//
// Contract
//   TrafficState(net, tg, interval, start): the current travel times (TravelTimeModel), the
//   free-flow travel times (the global plans' metric) and the MarkovEdgeStates, observed every
//   `interval` seconds from `start` (the first observation is due at start + interval).
//   update(sim, on_edge), once per simulator step: the clock must not go back (nor be NaN) since
//   the previous call (InvalidArgument naming both times); when the simulator's clock has crossed
//   the next observation time, every edge's sim.observe() is folded into the travel times
//   (SUMO-style smoothing), the Markov chain and the storage model (storage()) and handed to
//   on_edge(edge, observation), and, from
//   a TurnObservingSimulator, every turn's observe_turn() into the travel times' turn queues; the
//   next observation time then moves past the clock in steps of `interval`. Returns whether it
//   observed.
//   observations() counts the observations folded in, plus one (it starts at 1): a vehicle that
//   decided at observations() == n decided on the same travel times as one at n.
//   since_observation(now): seconds from the end of the latest observed interval to now.
//   Checked (InvalidArgument): the clock; interval > 0 (the Markov options); what the simulator
//   reports, by the models' own checks.
//   Complexity: update O(edges + turns) when it observes, O(1) otherwise.
#pragma once

#include <cmath>
#include <cstdint>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/navigate/simulator.hpp"
#include "dynroute/road/edge_attributes.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/storage.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute::navigate {

class TrafficState {
 public:
  TrafficState(const road::RoadNetwork& net, const road::TurnGraph& tg, double interval,
               double start)
      : tg_(&tg),
        interval_(interval),
        current_(net, tg),
        free_flow_(net, tg),
        markov_(road::edge_free_flow_times(net, tg), road::edge_classes(net, tg),
                markov_options(interval)),
        storage_(net, tg),
        next_observation_(start + interval) {}

  template <TrafficSimulator S, class OnEdge>
  bool update(const S& sim, const OnEdge& on_edge);

  const traffic::TravelTimeModel& current() const noexcept { return current_; }
  const traffic::TravelTimeModel& free_flow() const noexcept { return free_flow_; }
  const traffic::MarkovEdgeStates& markov() const noexcept { return markov_; }
  const traffic::StorageModel& storage() const noexcept { return storage_; }
  double interval() const noexcept { return interval_; }
  std::uint64_t observations() const noexcept { return observations_; }
  double since_observation(double now) const noexcept {
    return now - (next_observation_ - interval_);
  }

 private:
  static traffic::MarkovOptions markov_options(double interval) {
    traffic::MarkovOptions m;
    m.interval = interval;
    return m;
  }

  const road::TurnGraph* tg_;
  double interval_;
  traffic::TravelTimeModel current_;
  traffic::TravelTimeModel free_flow_;
  traffic::MarkovEdgeStates markov_;
  traffic::StorageModel storage_;
  double next_observation_;
  double last_update_ = -INFINITY;  // the simulator's time at the previous update()
  std::uint64_t observations_ = 1;
};

template <TrafficSimulator S, class OnEdge>
bool TrafficState::update(const S& sim, const OnEdge& on_edge) {
  const double now = sim.time();
  if (!(now >= last_update_)) {
    throw InvalidArgument("Navigator::update: the simulator's time " +
                          dynroute::detail::number_to_string(now) +
                          " s is before the previous update's " +
                          dynroute::detail::number_to_string(last_update_) + " s");
  }
  last_update_ = now;
  if (now < next_observation_) return false;
  for (std::uint32_t v = 0; v < tg_->graph.num_nodes(); ++v) {
    const traffic::EdgeObservation obs = sim.observe(NodeId(v));
    current_.observe(NodeId(v), obs);
    markov_.observe(NodeId(v), obs);
    storage_.observe(NodeId(v), obs);
    on_edge(NodeId(v), obs);
  }
  if constexpr (TurnObservingSimulator<S>) {
    for (std::uint32_t a = 0; a < tg_->graph.num_arcs(); ++a) {
      current_.observe_turn(ArcId(a), sim.observe_turn(ArcId(a)));
    }
  }
  ++observations_;
  while (next_observation_ <= sim.time()) next_observation_ += interval_;
  return true;
}

}  // namespace dynroute::navigate
