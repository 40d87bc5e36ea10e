// Reader for SUMO demand files (.rou.xml, .trips.xml): the vehicles a simulator driver inserts.
// Needs pugixml (dynroute::sumo).
//
// Contract
//   Keeps, in order of departure (ties in file order): every <vehicle> with its route (an embedded
//   <route edges="..."/>, or route="ID" naming a top-level <route id=... edges=...>) and every
//   <trip> with its from, to and optional via edges (a from or to on a junction's internal edge,
//   id ":...", which SUMO accepts, is left invalid); each with id, depart (s) and the vehicle class
//   of its <vType> (vClass, default passenger; a vehicle without type is a passenger car).
//   Checked, as ParseError naming file:line: malformed XML; a root other than <routes>; a missing
//   id or depart; a depart that is not a number (SUMO's "triggered", "now" and the like are not
//   supported) or is negative; an edge id that `net` lacks; an unknown vType or route id; an empty
//   route; a trip without from or to; a repeated vehicle, vType or route id; <flow> and
//   <personTrip> elements (not supported); an unknown vehicle class.
//   Several files (read_sumo_demand) are read as SUMO loads them, in the order given (its
//   additional files, then its route files): a vType or route id defined in one is known to the
//   files after it, a vehicle id is unique across all, and the result is sorted over all of them.
//   A file's root may be <routes> or <additional> (SUMO's additional files carry vTypes and routes
//   beside detectors and outputs, which are skipped).
//   Complexity: O(file size) plus a hash lookup per edge id.
#pragma once

#include <pugixml.hpp>

#include <algorithm>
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

// One vehicle of the demand: a route to follow, or a trip from one edge to another.
struct Demand {
  std::string id;
  double depart = 0;  // s
  road::VehicleClasses vehicle_class = road::passenger;
  std::vector<road::EdgeId> route;  // a <vehicle>'s edges; empty for a trip
  road::EdgeId from, to;  // the route's ends, or the trip's (invalid: a junction's internal edge)
  std::vector<road::EdgeId> via;  // a trip's via edges
  bool is_trip() const noexcept { return route.empty(); }
};

// The text of one file of the demand, and what names it in errors.
struct DemandText {
  std::string text, source;
};

// Parses the files in order (see the contract); their edges belong to `net`.
std::vector<Demand> parse_sumo_demand(const std::vector<DemandText>& files,
                                      const road::RoadNetwork& net);

// Parses the text of one route file whose edges belong to `net`; `source` names it in errors.
inline std::vector<Demand> parse_sumo_routes(const std::string& text, const std::string& source,
                                             const road::RoadNetwork& net) {
  return parse_sumo_demand({DemandText{text, source}}, net);
}

DYNROUTE_FILE_ABI_BEGIN  // they call read_file, whose body depends on DYNROUTE_WITH_ZLIB
    inline std::vector<Demand>
    read_sumo_routes(const std::string& path, const road::RoadNetwork& net) {
  return parse_sumo_routes(read_file(path), path, net);
}

// Reads the files in the order SUMO loads them: additional files first, then route files.
inline std::vector<Demand> read_sumo_demand(const std::vector<std::string>& paths,
                                            const road::RoadNetwork& net) {
  std::vector<DemandText> files;
  for (const std::string& path : paths) files.push_back({read_file(path), path});
  return parse_sumo_demand(files, net);
}
DYNROUTE_FILE_ABI_END

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

// What the files of one demand share: the ids seen so far and the vehicles read.
struct DemandTables {
  std::unordered_map<std::string, road::VehicleClasses> types;
  std::unordered_map<std::string, std::vector<road::EdgeId>> routes;
  std::unordered_set<std::string> ids;
  std::vector<Demand> demand;
};

// Reads one file into the shared tables.
class SumoRoutesParser : XmlReader {
 public:
  SumoRoutesParser(const DemandText& file, const road::RoadNetwork& net, DemandTables& tables)
      : XmlReader(file.text, file.source), net_(net), tables_(tables) {}

  void run() {
    pugi::xml_document doc;
    load(doc);
    pugi::xml_node root = doc.child("additional");
    if (!root) root = this->root(doc, "routes", "SUMO route file");
    for (pugi::xml_node child : root.children()) read_element(child);
  }

 private:
  void read_element(pugi::xml_node node) {
    const std::string_view name = node.name();
    if (name == "vType") {
      read_type(node);
    } else if (name == "route") {
      read_named_route(node);
    } else if (name == "vehicle") {
      read_vehicle(node);
    } else if (name == "trip") {
      read_trip(node);
    } else if (name == "flow" || name == "personTrip" || name == "person") {
      std::string message = "<";  // (appended: GCC 12 warns falsely on "<" + std::string)
      message += name;
      message += "> is not supported; give each vehicle or trip";
      fail(node, message);
    }
  }

  void read_type(pugi::xml_node node) {
    const std::string id = required(node, "id");
    const std::string vclass =
        node.attribute("vClass") ? node.attribute("vClass").value() : std::string("passenger");
    const road::VehicleClasses bit = road::vehicle_class_bit(vclass);
    if (bit == 0) fail(node, "unknown vehicle class '" + vclass + "' of vType '" + id + "'");
    if (!tables_.types.emplace(id, bit).second) fail(node, "vType id '" + id + "' appears twice");
  }

  std::vector<road::EdgeId> edges(pugi::xml_node node, const char* attr, bool required_attr) {
    const std::string list = required_attr ? required(node, attr) : node.attribute(attr).value();
    std::vector<road::EdgeId> out;
    std::size_t i = 0;
    while (i < list.size()) {
      while (i < list.size() && list[i] == ' ') ++i;
      const std::size_t start = i;
      while (i < list.size() && list[i] != ' ') ++i;
      if (i > start) out.push_back(edge(node, list.substr(start, i - start)));
    }
    return out;
  }
  road::EdgeId edge(pugi::xml_node node, const std::string& id) const {
    const auto it = net_.edge_by_id.find(id);
    if (it == net_.edge_by_id.end()) {
      fail(node, "edge '" + id + "' is not in the network " + net_.source);
    }
    return it->second;
  }

  void read_named_route(pugi::xml_node node) {
    const std::string id = required(node, "id");
    std::vector<road::EdgeId> route = edges(node, "edges", true);
    if (route.empty()) fail(node, "route '" + id + "' has no edges");
    if (!tables_.routes.emplace(id, std::move(route)).second) {
      fail(node, "route id '" + id + "' appears twice");
    }
  }

  Demand start(pugi::xml_node node) {
    Demand d;
    d.id = required(node, "id");
    if (!tables_.ids.insert(d.id).second) fail(node, "vehicle id '" + d.id + "' appears twice");
    d.depart = number(node, "depart");
    if (d.depart < 0) fail(node, "vehicle '" + d.id + "' departs at a negative time");
    if (const pugi::xml_attribute type = node.attribute("type")) {
      const auto it = tables_.types.find(type.value());
      if (it == tables_.types.end()) {
        fail(node, "vehicle '" + d.id + "' has unknown vType '" + type.value() + "'");
      }
      d.vehicle_class = it->second;
    }
    return d;
  }

  void read_vehicle(pugi::xml_node node) {
    Demand d = start(node);
    if (const pugi::xml_attribute named = node.attribute("route")) {
      const auto it = tables_.routes.find(named.value());
      if (it == tables_.routes.end()) {
        fail(node, "vehicle '" + d.id + "' names unknown route '" + named.value() + "'");
      }
      d.route = it->second;
    } else if (const pugi::xml_node embedded = node.child("route")) {
      d.route = edges(embedded, "edges", true);
      if (d.route.empty()) fail(embedded, "vehicle '" + d.id + "' has a route without edges");
    } else {
      fail(node, "vehicle '" + d.id + "' has no route (give route=\"ID\" or a <route> inside)");
    }
    d.from = d.route.front();
    d.to = d.route.back();
    tables_.demand.push_back(std::move(d));
  }

  // A trip's from or to edge; invalid for a junction's internal edge (":J_0"), which the net
  // reader does not keep but SUMO accepts there.
  road::EdgeId trip_end(pugi::xml_node node, const char* attr) const {
    const std::string id = required(node, attr);
    if (id.starts_with(':')) return road::EdgeId::invalid();
    return edge(node, id);
  }

  void read_trip(pugi::xml_node node) {
    Demand d = start(node);
    d.from = trip_end(node, "from");
    d.to = trip_end(node, "to");
    d.via = edges(node, "via", false);
    tables_.demand.push_back(std::move(d));
  }

  const road::RoadNetwork& net_;
  DemandTables& tables_;
};

}  // namespace detail

inline std::vector<Demand> parse_sumo_demand(const std::vector<DemandText>& files,
                                             const road::RoadNetwork& net) {
  detail::DemandTables tables;
  for (const DemandText& file : files) detail::SumoRoutesParser(file, net, tables).run();
  std::stable_sort(tables.demand.begin(), tables.demand.end(),
                   [](const Demand& a, const Demand& b) { return a.depart < b.depart; });
  return std::move(tables.demand);
}

}  // namespace dynroute::io
