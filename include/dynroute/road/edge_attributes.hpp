// Per-edge attributes of the turn graph's nodes that the estimators group or scale by: edge
// classes and free-flow times (per edge; road::free_flow_times gives the per-turn metric).
//
// Contract
//   edge_classes(net, tg): one class id per turn-graph node, equal for edges of the same speed
//   limit (rounded to 1 m/s), lane count (1, 2, 3 or more) and end junction signalised or not;
//   ids are numbered 0, 1, ... in order of first appearance.
//   edge_free_flow_times(net, tg): length / speed limit per node, at least 0.01 s (SUMO nets may
//   hold edges of length 0).
//   Complexity: O(nodes log classes) and O(nodes).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"

namespace dynroute::road {

inline std::vector<std::uint32_t> edge_classes(const RoadNetwork& net, const TurnGraph& tg) {
  std::map<std::tuple<long, std::uint32_t, bool>, std::uint32_t> ids;
  std::vector<std::uint32_t> out(tg.graph.num_nodes());
  for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
    const EdgeId e = tg.edge[NodeId(v)];
    const Edge& edge = net.edges[e];
    const bool signal = is_signalised(net.junctions[edge.to]);
    const auto key = std::make_tuple(std::lround(net.edge_speed(e, tg.classes)),
                                     std::min<std::uint32_t>(edge.lane_count, 3), signal);
    out[v] = ids.try_emplace(key, static_cast<std::uint32_t>(ids.size())).first->second;
  }
  return out;
}

inline std::vector<double> edge_free_flow_times(const RoadNetwork& net, const TurnGraph& tg) {
  std::vector<double> out(tg.graph.num_nodes());
  for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
    const EdgeId e = tg.edge[NodeId(v)];
    constexpr double shortest = 0.01;  // s: SUMO nets may hold edges of length 0
    out[v] = std::max(shortest, net.edge_length(e) / net.edge_speed(e, tg.classes));
  }
  return out;
}

}  // namespace dynroute::road
