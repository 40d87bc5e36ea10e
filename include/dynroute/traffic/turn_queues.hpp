// TurnQueueEstimator: the queue that stands in front of one turn, from the halting vehicles a
// simulator counts in each lane. Where an edge's lanes serve different turns, the edge's mean time
// hides a queue that only the vehicles bound for one turn meet; this estimates that excess.
//
// Contract
//   TurnQueueEstimator(net, tg, options): an edge is observed where its lanes are turn-specific
//   (road::turn_lanes differs between its turns); its car lanes are the lanes any of its turns
//   leaves from (not sidewalks, bus or bicycle lanes). Each car lane discharges one vehicle every
//   options.discharge_headway seconds of green, its green share being the mean over the turns
//   that leave from it of green / cycle (1 for a turn without a signal), at least
//   options.min_green_share.
//   A simulator feeds it every step: add_halting(edge, lane, vehicles) for the car lanes of the
//   observed edges it reads (lanes it skips count 0), then end_step(). close_interval() turns the
//   interval's mean halting vehicles into seconds: per turn, the mean over its lanes of
//   discharge time x mean halting vehicles, less the same mean over all the edge's car lanes; the
//   sums start again. excess(turn) gives the latest closed value, nothing for a turn of an edge
//   that is not observed or before the first interval closes: what TurnObservingSimulator's
//   observe_turn() returns (navigate/simulator.hpp).
//   Checked (InvalidArgument): options (headway > 0, 0 < min_green_share <= 1); add_halting's
//   edge (observed) and lane (a car lane of it) and vehicles (finite, >= 0).
//   Complexity: add_halting O(1); close_interval O(turns x lanes per edge); memory O(lanes).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/capacity.hpp"

namespace dynroute::traffic {

class TurnQueueEstimator {
 public:
  TurnQueueEstimator(const road::RoadNetwork& net, const road::TurnGraph& tg,
                     DischargeOptions options = {});

  bool observed(NodeId edge) const noexcept { return first_slot_[edge.index()] >= 0; }
  // Bit i set: lane i of the edge is a car lane (0 for an edge that is not observed).
  std::uint64_t car_lanes(NodeId edge) const noexcept { return car_lanes_[edge.index()]; }
  void add_halting(NodeId edge, std::uint32_t lane, double vehicles);
  void end_step() noexcept { steps_ += 1; }
  void close_interval();
  std::optional<double> excess(ArcId turn) const {
    const double seconds = closed_[turn.index()];
    return std::isnan(seconds) ? std::nullopt : std::optional<double>(seconds);
  }

 private:
  double closed_excess(ArcId turn) const;

  const road::RoadNetwork* net_;
  const road::TurnGraph* tg_;
  DischargeOptions o_;
  ArcArray<std::uint64_t> turn_lanes_;
  std::vector<std::int32_t> first_slot_;  // by node: its first lane slot (-1: not observed)
  std::vector<std::uint64_t> car_lanes_;  // by node
  std::vector<double> discharge_;         // by slot: s per halting vehicle (headway / green)
  std::vector<double> halting_steps_;     // by slot, over the open interval
  double steps_ = 0;                      // of the open interval
  std::vector<double> closed_;            // by turn (NaN: none)
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline TurnQueueEstimator::TurnQueueEstimator(const road::RoadNetwork& net,
                                              const road::TurnGraph& tg, DischargeOptions options)
    : net_(&net), tg_(&tg), o_(options), turn_lanes_(road::turn_lanes(net, tg)) {
  check(o_, "TurnQueueEstimator");
  const std::size_t n = tg.graph.num_nodes();
  first_slot_.assign(n, -1);
  car_lanes_.assign(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) {
    std::uint64_t all = 0;
    for (ArcId a : tg.graph.out_arcs(NodeId(v))) all |= turn_lanes_[a];
    bool specific = false;
    for (ArcId a : tg.graph.out_arcs(NodeId(v))) specific = specific || turn_lanes_[a] != all;
    if (!specific) continue;
    car_lanes_[v] = all;
    first_slot_[v] = static_cast<std::int32_t>(discharge_.size());
    for (std::uint32_t i = 0; i < net.edges[tg.edge[NodeId(v)]].lane_count; ++i) {
      discharge_.push_back(o_.discharge_headway /
                           lane_green_share(net, tg, turn_lanes_, NodeId(v), i, o_));
    }
  }
  halting_steps_.assign(discharge_.size(), 0.0);
  closed_.assign(tg.graph.num_arcs(), std::nan(""));
}

inline void TurnQueueEstimator::add_halting(NodeId edge, std::uint32_t lane, double vehicles) {
  if (!edge.valid() || edge.index() >= first_slot_.size() || !observed(edge) || lane >= 64 ||
      (car_lanes(edge) >> lane & 1u) == 0 || !(vehicles >= 0) || !std::isfinite(vehicles)) {
    throw InvalidArgument(
        "TurnQueueEstimator::add_halting: edge " + std::to_string(edge.valid() ? edge.value() : 0) +
        " lane " + std::to_string(lane) + " with " + dynroute::detail::number_to_string(vehicles) +
        " vehicles (need a car lane of an observed edge and a count >= 0)");
  }
  halting_steps_[static_cast<std::size_t>(first_slot_[edge.index()]) + lane] += vehicles;
}

inline double TurnQueueEstimator::closed_excess(ArcId a) const {
  const NodeId from = tg_->graph.tail(a);
  if (!observed(from)) return std::nan("");
  const auto first = static_cast<std::size_t>(first_slot_[from.index()]);
  const std::uint32_t lanes = net_->edges[tg_->edge[from]].lane_count;
  double turn_discharge = 0, turn_lanes = 0, all_discharge = 0, all_lanes = 0;
  for (std::uint32_t lane = 0; lane < lanes && lane < 64; ++lane) {
    if ((car_lanes_[from.index()] >> lane & 1u) == 0) continue;
    const std::size_t slot = first + lane;
    const double discharge = discharge_[slot] * halting_steps_[slot] / std::max(1.0, steps_);
    all_discharge += discharge;
    all_lanes += 1;
    if ((turn_lanes_[a] >> lane & 1u) == 0) continue;
    turn_discharge += discharge;
    turn_lanes += 1;
  }
  if (turn_lanes == 0) return std::nan("");
  return turn_discharge / turn_lanes - all_discharge / all_lanes;
}

inline void TurnQueueEstimator::close_interval() {
  for (std::uint32_t i = 0; i < tg_->graph.num_arcs(); ++i) closed_[i] = closed_excess(ArcId(i));
  std::fill(halting_steps_.begin(), halting_steps_.end(), 0.0);
  steps_ = 0;
}

}  // namespace dynroute::traffic
