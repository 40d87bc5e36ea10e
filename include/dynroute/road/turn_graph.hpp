// The turn graph of a road network: the graph on which SUMO accepts every route.
//
// Contract
//   build_turn_graph(net, classes): one node per normal edge with a lane that admits one of
//   `classes` (default: passenger cars), in the net's edge order; one arc e -> f per ordered pair
//   of such edges joined by at least one connection whose from- and to-lanes both admit the
//   classes. Each arc keeps one representative connection (the one with the shortest internal-lane
//   time; the first in the file on ties). A path in this graph, read as its nodes' edge ids, is a
//   route SUMO accepts for that class. Metrics are separate: free_flow_times() gives, per arc e ->
//   f, the time through the junction (internal lanes) plus the time along f at its fastest admitted
//   lane's speed limit; the start edge of a route is never counted (the vehicle is on it already).
//   turn_lengths() is the same in m. turn_lanes() gives, per arc e -> f, the set of e's lanes
//   (bit i: lane index i, lanes 0 to 63) from which a connection admitting the classes leads into
//   f: where the sets of an edge's turns differ, its lanes are turn-specific and a queue on one
//   lane delays one turn only. Complexity: O(edges + lanes + connections).
//   passes_a_junction_twice(net, tg, nodes): whether the route (its first edge's start junction,
//   then each edge's end junction) meets a junction twice: a U-turn or a loop back onto itself,
//   which the turn graph's loopless paths still allow. O(route log route).
//   has_u_turn(net, tg, nodes, yielding_only): whether one of the route's turns is a turnaround
//   (its representative connection has dir="t"); with yielding_only, one that must yield to
//   other streams (no signal, state other than M). O(route * out-degree).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/graph/static_digraph.hpp"
#include "dynroute/road/road_network.hpp"

namespace dynroute::road {

struct TurnGraph {
  StaticDigraph graph;
  NodeArray<EdgeId> edge;             // the SUMO edge of each node
  IdVector<EdgeId, NodeId> node;      // the node of each edge (invalid: not usable by the classes)
  ArcArray<ConnectionId> connection;  // the connection representing each turn
  VehicleClasses classes = passenger;

  // The node of a SUMO edge id. Throws UnknownId for an id the net lacks, InvalidArgument for an
  // edge the vehicle classes cannot use.
  NodeId node_of(const RoadNetwork& net, const std::string& sumo_edge_id) const {
    const EdgeId e = net.edge(sumo_edge_id);
    if (!node[e].valid()) {
      throw InvalidArgument("edge '" + sumo_edge_id +
                            "' has no lane that admits the vehicle class of this turn graph");
    }
    return node[e];
  }
  const std::string& sumo_id(const RoadNetwork& net, NodeId v) const {
    return net.edges[edge[v]].id;
  }

  // The turn from edge `from` to edge `to` (one arc per pair), or an invalid id if there is none.
  ArcId turn(NodeId from, NodeId to) const {
    for (ArcId a : graph.out_arcs(from)) {
      if (graph.head(a) == to) return a;
    }
    return ArcId::invalid();
  }

  // The SUMO route (edge ids) of a node sequence.
  std::vector<std::string> route(const RoadNetwork& net, const std::vector<NodeId>& nodes) const {
    std::vector<std::string> ids;
    ids.reserve(nodes.size());
    for (NodeId v : nodes) ids.push_back(sumo_id(net, v));
    return ids;
  }
};

inline TurnGraph build_turn_graph(const RoadNetwork& net, VehicleClasses classes = passenger) {
  TurnGraph tg;
  tg.classes = classes;
  tg.node.assign(net.edges.size(), NodeId::invalid());
  for (std::uint32_t i = 0; i < net.edges.size(); ++i) {
    const EdgeId e(i);
    if (!net.edge_allows(e, classes)) continue;
    tg.node[e] = NodeId(static_cast<std::uint32_t>(tg.edge.size()));
    tg.edge.push_back(e);
  }
  // One candidate per usable lane-to-lane connection; keep the best per (from, to) pair.
  struct Turn {
    NodeId from, to;
    ConnectionId conn;
  };
  std::vector<Turn> turns;
  for (std::uint32_t i = 0; i < net.connections.size(); ++i) {
    const Connection& c = net.connections[ConnectionId(i)];
    const NodeId u = tg.node[c.from];
    const NodeId v = tg.node[c.to];
    if (!u.valid() || !v.valid()) continue;
    if ((net.lane(c.from, c.from_lane).allowed & classes) == 0) continue;
    if ((net.lane(c.to, c.to_lane).allowed & classes) == 0) continue;
    turns.push_back({u, v, ConnectionId(i)});
  }
  std::stable_sort(turns.begin(), turns.end(), [&](const Turn& a, const Turn& b) {
    if (a.from != b.from) return a.from < b.from;
    if (a.to != b.to) return a.to < b.to;
    return net.connections[a.conn].via_time < net.connections[b.conn].via_time;
  });
  std::vector<ArcEnds> arcs;
  std::vector<ConnectionId> conn;
  for (std::size_t i = 0; i < turns.size(); ++i) {
    if (i > 0 && turns[i].from == turns[i - 1].from && turns[i].to == turns[i - 1].to) continue;
    arcs.push_back({turns[i].from, turns[i].to});
    conn.push_back(turns[i].conn);
  }
  std::vector<ArcId> arc_of_input;
  tg.graph = StaticDigraph(tg.edge.size(), arcs, &arc_of_input);
  tg.connection.assign(arcs.size(), ConnectionId::invalid());
  for (std::size_t i = 0; i < arcs.size(); ++i) tg.connection[arc_of_input[i]] = conn[i];
  return tg;
}

// Free-flow travel time (s) of each turn e -> f: the internal lanes, then f at its speed limit.
inline ArcArray<double> free_flow_times(const RoadNetwork& net, const TurnGraph& tg) {
  ArcArray<double> t(tg.graph.num_arcs());
  for (std::uint32_t i = 0; i < tg.graph.num_arcs(); ++i) {
    const ArcId a(i);
    const Connection& c = net.connections[tg.connection[a]];
    t[a] = c.via_time + net.edge_length(c.to) / net.edge_speed(c.to, tg.classes);
  }
  return t;
}

// Length (m) of each turn e -> f: the internal lanes plus the length of f.
inline ArcArray<double> turn_lengths(const RoadNetwork& net, const TurnGraph& tg) {
  ArcArray<double> len(tg.graph.num_arcs());
  for (std::uint32_t i = 0; i < tg.graph.num_arcs(); ++i) {
    const ArcId a(i);
    const Connection& c = net.connections[tg.connection[a]];
    len[a] = c.via_length + net.edge_length(c.to);
  }
  return len;
}

// The lanes of each turn's from-edge that lead into its to-edge (bit i: lane index i). Lanes past
// index 63 are left out (no SUMO net in use has more than 8 lanes on an edge).
inline ArcArray<std::uint64_t> turn_lanes(const RoadNetwork& net, const TurnGraph& tg) {
  ArcArray<std::uint64_t> lanes(tg.graph.num_arcs(), 0);
  for (const Connection& c : net.connections) {
    const NodeId u = tg.node[c.from];
    const NodeId v = tg.node[c.to];
    if (!u.valid() || !v.valid() || c.from_lane >= 64) continue;
    if ((net.lane(c.from, c.from_lane).allowed & tg.classes) == 0) continue;
    if ((net.lane(c.to, c.to_lane).allowed & tg.classes) == 0) continue;
    const ArcId a = tg.turn(u, v);
    if (a.valid()) lanes[a] |= std::uint64_t{1} << c.from_lane;
  }
  return lanes;
}

inline bool passes_a_junction_twice(const RoadNetwork& net, const TurnGraph& tg,
                                    std::span<const NodeId> nodes) {
  if (nodes.empty()) return false;
  std::vector<JunctionId> junctions;
  junctions.reserve(nodes.size() + 1);
  junctions.push_back(net.edges[tg.edge[nodes.front()]].from);
  for (NodeId v : nodes) junctions.push_back(net.edges[tg.edge[v]].to);
  std::sort(junctions.begin(), junctions.end());
  return std::adjacent_find(junctions.begin(), junctions.end()) != junctions.end();
}

inline bool has_u_turn(const RoadNetwork& net, const TurnGraph& tg, std::span<const NodeId> nodes,
                       bool yielding_only = false) {
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    const ArcId a = tg.turn(nodes[i - 1], nodes[i]);
    if (!a.valid()) continue;
    const Connection& c = net.connections[tg.connection[a]];
    if (c.direction != 't') continue;
    if (!yielding_only || (!c.traffic_light.valid() && c.state != 'M')) return true;
  }
  return false;
}

}  // namespace dynroute::road
