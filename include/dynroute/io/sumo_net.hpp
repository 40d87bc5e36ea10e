// Reader for SUMO network files (.net.xml, and .net.xml.gz with dynroute::gzip). Needs pugixml:
// link the CMake target dynroute::sumo.
//
// Contract
//   Keeps: normal edges (internal, crossing and walkingarea edges are skipped) with their lanes
//   (length, speed, allowed vehicle classes from allow/disallow), non-internal junctions with type
//   and coordinates, the first program of every traffic light (its phases and offset, the cycle
//   length and, per link index, the green time per cycle), and every connection between two
//   normal edges, with the length and free-flow time of the internal lanes it crosses (the whole
//   `via` chain, so internal junctions are counted where SUMO counts them).
//   Checked, as ParseError naming file:line: malformed XML; a missing root <net>; missing or
//   non-numeric required attributes (inf and NaN are not numbers here); optional integer
//   attributes (priority, lane index) that do not parse whole; any lane, internal ones included,
//   with a length outside [0, 1e9] m, a speed <= 0 or a time length / speed above 1e9 s; unknown
//   vehicle classes; edges naming unknown junctions; connections naming unknown edges, lanes past
//   the edge's lane count, unknown traffic lights or a link index past the program's state length;
//   a repeated edge or junction id. Complexity: O(file size).
#pragma once

#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/io/detail/xml_reader.hpp"
#include "dynroute/io/file.hpp"
#include "dynroute/road/road_network.hpp"

namespace dynroute::io {

// Parses the text of a .net.xml; `source` names it in errors.
road::RoadNetwork parse_sumo_net(const std::string& text, const std::string& source);

// Reads and parses a .net.xml or .net.xml.gz file.
DYNROUTE_FILE_ABI_BEGIN  // it calls read_file, whose body depends on DYNROUTE_WITH_ZLIB
    inline road::RoadNetwork
    read_sumo_net(const std::string& path) {
  return parse_sumo_net(read_file(path), path);
}
DYNROUTE_FILE_ABI_END

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

class SumoNetParser : XmlReader {
 public:
  SumoNetParser(const std::string& text, const std::string& source) : XmlReader(text, source) {}

  road::RoadNetwork run() {
    pugi::xml_document doc;
    load(doc);
    const pugi::xml_node root = this->root(doc, "net", "SUMO network");
    net_.source = source();
    for (pugi::xml_node e : root.children("edge")) read_edge(e);
    for (pugi::xml_node j : root.children("junction")) read_junction(j);
    resolve_edge_ends();
    for (pugi::xml_node tl : root.children("tlLogic")) read_traffic_light(tl);
    // Connections inside junctions first (they chain internal lanes), then those between edges.
    for (pugi::xml_node c : root.children("connection")) read_internal_connection(c);
    for (pugi::xml_node c : root.children("connection")) read_connection(c);
    return std::move(net_);
  }

 private:
  struct InternalLane {
    double length = 0;
    double speed = 0;
    std::string next_via;  // the next internal lane of the chain, if any
  };

  static std::string short_number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return text;
  }
  // A lane's length must be in [0, 1e9] m, its speed > 0 and the time to drive it at most 1e9 s
  // (internal lanes too: they time the turns). The bounds keep every sum of lane times finite:
  // finite values like length 1e308 at speed 1e-300 would overflow to an infinite turn time.
  void check_lane(pugi::xml_node l, const std::string& id, double length, double speed) const {
    if (length < 0 || length > 1e9 || speed <= 0 || !(length / speed <= 1e9)) {
      fail(l, "lane '" + id + "' has length " + short_number(length) + " and speed " +
                  short_number(speed) +
                  "; need 0 <= length <= 1e9 m, speed > 0 and "
                  "length / speed <= 1e9 s");
    }
  }
  road::VehicleClasses classes(pugi::xml_node node, const char* attr) const {
    const std::string_view list = node.attribute(attr).value();
    road::VehicleClasses bits = 0;
    std::size_t i = 0;
    while (i < list.size()) {
      while (i < list.size() && list[i] == ' ') ++i;
      const std::size_t start = i;
      while (i < list.size() && list[i] != ' ') ++i;
      if (i == start) break;
      const std::string_view name = list.substr(start, i - start);
      if (name == "all") {
        bits = road::all_vehicle_classes;
        continue;
      }
      const road::VehicleClasses bit = road::vehicle_class_bit(name);
      if (bit == 0) {
        fail(node, "unknown vehicle class '" + std::string(name) + "' in " + attr + "=\"" +
                       std::string(list) + "\"");
      }
      bits |= bit;
    }
    return bits;
  }

  void read_edge(pugi::xml_node e) {
    const std::string id = required(e, "id");
    const std::string function = e.attribute("function").value();
    if (function == "internal") {
      for (pugi::xml_node l : e.children("lane")) {
        const std::string lane_id = required(l, "id");
        const double length = number(l, "length"), speed = number(l, "speed");
        check_lane(l, lane_id, length, speed);
        internal_[lane_id] = InternalLane{length, speed, {}};
      }
      return;
    }
    if (function == "crossing" || function == "walkingarea") {
      skipped_edges_.insert(id);
      return;
    }
    if (net_.edge_by_id.count(id) != 0) fail(e, "edge id '" + id + "' appears twice");
    const road::EdgeId eid(static_cast<std::uint32_t>(net_.edges.size()));
    road::Edge edge;
    edge.id = id;
    edge.name = e.attribute("name").value();
    edge.priority = integer<int>(e, "priority", 0);
    edge.first_lane = road::LaneId(static_cast<std::uint32_t>(net_.lanes.size()));
    edge_ends_.push_back({required(e, "from"), required(e, "to"), e});
    std::vector<road::Lane> lanes;
    for (pugi::xml_node l : e.children("lane")) {
      road::Lane lane;
      lane.id = required(l, "id");
      lane.edge = eid;
      lane.length = number(l, "length");
      lane.speed = number(l, "speed");
      check_lane(l, lane.id, lane.length, lane.speed);
      if (l.attribute("allow")) {
        lane.allowed = classes(l, "allow");
      } else if (l.attribute("disallow")) {
        lane.allowed = road::all_vehicle_classes & ~classes(l, "disallow");
      }
      const auto idx = integer<std::uint32_t>(l, "index", static_cast<std::uint32_t>(lanes.size()));
      if (idx != lanes.size()) {
        fail(l, "lane '" + lane.id + "' has index " + std::to_string(idx) + ", expected " +
                    std::to_string(lanes.size()) + " (lanes in index order)");
      }
      lanes.push_back(std::move(lane));
    }
    if (lanes.empty()) fail(e, "edge '" + id + "' has no lanes");
    edge.lane_count = static_cast<std::uint32_t>(lanes.size());
    for (road::Lane& lane : lanes) net_.lanes.push_back(std::move(lane));
    net_.edge_by_id.emplace(id, eid);
    net_.edges.push_back(std::move(edge));
  }

  void read_junction(pugi::xml_node j) {
    const std::string id = required(j, "id");
    const std::string type = j.attribute("type").value();
    if (type == "internal") return;
    if (net_.junction_by_id.count(id) != 0) fail(j, "junction id '" + id + "' appears twice");
    net_.junction_by_id.emplace(
        id, road::JunctionId(static_cast<std::uint32_t>(net_.junctions.size())));
    net_.junctions.push_back(road::Junction{id, type, number(j, "x"), number(j, "y")});
  }

  void resolve_edge_ends() {
    for (std::size_t i = 0; i < edge_ends_.size(); ++i) {
      road::Edge& edge = net_.edges[road::EdgeId(static_cast<std::uint32_t>(i))];
      for (auto [name, slot] :
           {std::pair{&edge_ends_[i].from, &edge.from}, std::pair{&edge_ends_[i].to, &edge.to}}) {
        const auto it = net_.junction_by_id.find(*name);
        if (it == net_.junction_by_id.end()) {
          fail(edge_ends_[i].node, "edge '" + edge.id + "' names unknown junction '" + *name + "'");
        }
        *slot = it->second;
      }
    }
  }

  void read_traffic_light(pugi::xml_node tl) {
    const std::string id = required(tl, "id");
    if (net_.traffic_light_by_id.count(id) != 0) return;  // keep the first program only
    road::TrafficLight light;
    light.id = id;
    light.program_id = tl.attribute("programID").value();
    light.type = tl.attribute("type").value();
    if (tl.attribute("offset")) light.offset = number(tl, "offset");
    // The first phase fixes the number of links; every other phase must agree.
    const std::size_t links = std::strlen(tl.child("phase").attribute("state").value());
    light.green.assign(links, 0.0);
    for (pugi::xml_node ph : tl.children("phase")) {
      const double duration = number(ph, "duration");
      if (duration < 0) fail(ph, "phase duration " + std::to_string(duration) + " is negative");
      const std::string state = required(ph, "state");
      if (state.size() != links) {
        fail(ph, "phase state '" + state + "' has " + std::to_string(state.size()) +
                     " links; the first phase of traffic light '" + id + "' has " +
                     std::to_string(links));
      }
      light.cycle += duration;
      for (std::size_t k = 0; k < links; ++k) {
        if (road::passes(state[k])) light.green[k] += duration;
      }
      light.phases.push_back({duration, state});
    }
    if (light.cycle <= 0) fail(tl, "traffic light '" + id + "' has no phases of positive duration");
    net_.traffic_light_by_id.emplace(
        id, road::TrafficLightId(static_cast<std::uint32_t>(net_.traffic_lights.size())));
    net_.traffic_lights.push_back(std::move(light));
  }

  // A connection that starts inside a junction: remember the next internal lane of the via chain.
  void read_internal_connection(pugi::xml_node c) {
    const std::string from = required(c, "from");
    const std::string via = c.attribute("via").value();
    if (from.empty() || from[0] != ':' || via.empty()) return;
    const auto it = internal_.find(from + "_" + std::to_string(index(c, "fromLane")));
    if (it != internal_.end()) it->second.next_via = via;
  }

  void read_connection(pugi::xml_node c) {
    const std::string from = required(c, "from");
    const std::string to = required(c, "to");
    const std::string via = c.attribute("via").value();
    if (!from.empty() && from[0] == ':') return;
    if (skipped_edges_.count(from) != 0 || skipped_edges_.count(to) != 0) return;
    road::Connection conn;
    for (auto [name, slot] : {std::pair{&from, &conn.from}, std::pair{&to, &conn.to}}) {
      const auto it = net_.edge_by_id.find(*name);
      if (it == net_.edge_by_id.end()) fail(c, "connection names unknown edge '" + *name + "'");
      *slot = it->second;
    }
    conn.from_lane = index(c, "fromLane");
    conn.to_lane = index(c, "toLane");
    for (auto [lane, edge] :
         {std::pair{conn.from_lane, conn.from}, std::pair{conn.to_lane, conn.to}}) {
      if (lane >= net_.edges[edge].lane_count) {
        fail(c, "connection names lane " + std::to_string(lane) + " of edge '" +
                    net_.edges[edge].id + "', which has " +
                    std::to_string(net_.edges[edge].lane_count) + " lanes");
      }
    }
    std::string next = via;
    for (std::size_t hops = 0; !next.empty(); ++hops) {
      const auto it = internal_.find(next);
      if (it == internal_.end())
        fail(c, "connection's via names unknown internal lane '" + next + "'");
      if (hops > internal_.size()) fail(c, "connection's via chain from '" + via + "' loops");
      conn.via_length += it->second.length;
      conn.via_time += it->second.length / it->second.speed;
      next = it->second.next_via;
    }
    if (c.attribute("tl")) {
      const std::string tl = c.attribute("tl").value();
      const auto it = net_.traffic_light_by_id.find(tl);
      if (it == net_.traffic_light_by_id.end()) {
        // Rail crossings and rail signals are run by SUMO itself and have no <tlLogic>.
        const auto j = net_.junction_by_id.find(tl);
        const std::string type =
            j == net_.junction_by_id.end() ? std::string() : net_.junctions[j->second].type;
        if (type == "rail_crossing" || type == "rail_signal") {
          net_.connections.push_back(finish(conn, c));
          return;
        }
        fail(c, "connection names unknown traffic light '" + tl + "'");
      }
      conn.traffic_light = it->second;
      conn.link_index = static_cast<std::int32_t>(index(c, "linkIndex"));
      const std::size_t links = net_.traffic_lights[it->second].green.size();
      if (static_cast<std::size_t>(conn.link_index) >= links) {
        fail(c, "linkIndex " + std::to_string(conn.link_index) + " is past the " +
                    std::to_string(links) + " links of traffic light '" + tl + "'");
      }
    }
    net_.connections.push_back(finish(conn, c));
  }

  static road::Connection finish(road::Connection conn, pugi::xml_node c) {
    const std::string_view dir = c.attribute("dir").value();
    const std::string_view state = c.attribute("state").value();
    conn.direction = dir.empty() ? '?' : dir[0];
    conn.state = state.empty() ? '?' : state[0];
    return conn;
  }

  struct EdgeEnds {
    std::string from, to;
    pugi::xml_node node;
  };

  road::RoadNetwork net_;
  std::unordered_map<std::string, InternalLane> internal_;
  std::unordered_set<std::string> skipped_edges_;
  std::vector<EdgeEnds> edge_ends_;
};

}  // namespace detail

inline road::RoadNetwork parse_sumo_net(const std::string& text, const std::string& source) {
  return detail::SumoNetParser(text, source).run();
}

}  // namespace dynroute::io
