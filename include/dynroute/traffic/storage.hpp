// StorageModel: how full each edge is, from the vehicles observed on it: the navigator's view of
// spillback (an edge near its storage passes queues back to the edges before it).
//
// Contract
//   StorageModel(net, tg, options): each turn-graph node's storage, capacity(edge) = lanes x
//   length / options.jam_spacing vehicles (at least 1).
//   observe(edge, obs): keeps obs.vehicles of the latest interval (negative: unknown, kept as 0).
//   occupancy(edge) = vehicles / capacity (1: the edge is full; the navigator's
//   NavigatorOptions::saturation says from where it sends no more vehicles in).
//   Checked (InvalidArgument): a finite jam_spacing > 0; observe() of an edge outside the turn
//   graph.
//   Complexity: O(edges) to build, O(1) per call.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/observation.hpp"

namespace dynroute::traffic {

struct StorageOptions {
  double jam_spacing = 7.5;  // m a standing vehicle takes (SUMO's car: 5 m long, 2.5 m gap)
};

class StorageModel {
 public:
  StorageModel(const road::RoadNetwork& net, const road::TurnGraph& tg, StorageOptions options = {})
      : o_(options), capacity_(tg.graph.num_nodes(), 1.0), vehicles_(tg.graph.num_nodes(), 0.0) {
    if (!(o_.jam_spacing > 0) || !std::isfinite(o_.jam_spacing)) {
      throw InvalidArgument("StorageModel: need a finite jam_spacing > 0 (got " +
                            dynroute::detail::number_to_string(o_.jam_spacing) + " m)");
    }
    for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
      const road::EdgeId e = tg.edge[NodeId(v)];
      const double lanes = std::max(1.0, static_cast<double>(net.edges[e].lane_count));
      capacity_[NodeId(v)] = std::max(1.0, lanes * net.edge_length(e) / o_.jam_spacing);
    }
  }

  void observe(NodeId edge, const EdgeObservation& obs) {
    if (!edge.valid() || edge.index() >= vehicles_.size()) {
      throw InvalidArgument("StorageModel::observe: edge " + to_string(edge) +
                            " is not in the turn graph");
    }
    vehicles_[edge] = std::max(0.0, obs.vehicles);
  }
  double capacity(NodeId edge) const { return capacity_[edge]; }
  double occupancy(NodeId edge) const { return vehicles_[edge] / capacity_[edge]; }
  const StorageOptions& options() const noexcept { return o_; }

 private:
  StorageOptions o_;
  NodeArray<double> capacity_, vehicles_;
};

}  // namespace dynroute::traffic
