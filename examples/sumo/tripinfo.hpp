// SUMO's tripinfo output (one <tripinfo> per vehicle; with --tripinfo-output.write-unfinished also
// the ones still driving at the end, arrival="-1") summed up per group of vehicles.
#pragma once

#include <pugixml.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <unordered_map>

#include "common/group_metrics.hpp"
#include "dynroute/core/error.hpp"
#include "sumo/teleport_log.hpp"

namespace sumo_driver {

struct Trip {
  bool arrived = false;
  double depart = 0;  // s, when it was inserted
  double duration = 0, depart_delay = 0, waiting = 0, time_loss = 0, route_length = 0;
  int reroutes = 0;
};

// `truncated_ok`: a run that SUMO did not finish (it was killed) leaves the file cut off; then the
// trips written before the cut are read and the rest is ignored.
inline std::unordered_map<std::string, Trip> read_tripinfo(const std::string& path,
                                                           bool truncated_ok = false) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_file(path.c_str());
  const bool cut_off = ok.status == pugi::status_end_element_mismatch ||
                       ok.status == pugi::status_bad_start_element ||
                       ok.status == pugi::status_bad_attribute ||
                       ok.status == pugi::status_bad_end_element;
  if (!ok && !(truncated_ok && cut_off)) {
    throw dynroute::ParseError(path, 0, std::string("unreadable: ") + ok.description());
  }
  std::unordered_map<std::string, Trip> trips;
  for (const pugi::xml_node t : doc.child("tripinfos").children("tripinfo")) {
    Trip trip;
    trip.arrived = t.attribute("arrival").as_double(-1) >= 0;
    trip.depart = t.attribute("depart").as_double(-1);
    trip.duration = t.attribute("duration").as_double();
    trip.depart_delay = t.attribute("departDelay").as_double();
    trip.waiting = t.attribute("waitingTime").as_double();
    trip.time_loss = t.attribute("timeLoss").as_double();
    trip.route_length = t.attribute("routeLength").as_double();
    trip.reroutes = t.attribute("rerouteNo").as_int();
    trips[t.attribute("id").as_string()] = trip;
  }
  return trips;
}

using driver_kit::GroupMetrics;

// The group's figures from SUMO's tripinfo (travel time = duration + depart delay), its members'
// teleports (as TraCI counted them, and by cause from SUMO's log), and `waiting` of its vehicles
// that SUMO had not inserted (counted in count).
template <class Members>
GroupMetrics summarise(const std::unordered_map<std::string, Trip>& trips, const Members& members,
                       const std::unordered_map<std::string, int>& teleports,
                       const std::unordered_map<std::string, TeleportCounts>& causes,
                       std::size_t waiting = 0) {
  GroupMetrics g;
  g.waiting_time = 0.0;
  g.teleports = 0;
  TeleportCounts by_cause{};
  g.waiting_to_insert = waiting;
  g.count = waiting;
  for (const std::string& id : members) {
    ++g.count;
    if (const auto tp = teleports.find(id); tp != teleports.end()) *g.teleports += tp->second;
    if (const auto c = causes.find(id); c != causes.end()) {
      for (std::size_t i = 0; i < by_cause.size(); ++i) by_cause[i] += c->second[i];
    }
    const auto it = trips.find(id);
    if (it == trips.end()) continue;
    const Trip& t = it->second;
    g.reroutes += t.reroutes;
    if (!t.arrived) continue;
    ++g.arrived;
    g.travel_time += t.duration + t.depart_delay;
    g.duration += t.duration;
    *g.waiting_time += t.waiting;
    g.time_loss += t.time_loss;
    g.route_length += t.route_length;
  }
  g.teleports_by_cause.emplace();
  for (std::size_t i = 0; i < by_cause.size(); ++i) {
    (*g.teleports_by_cause)[teleport_cause_names[i]] = by_cause[i];
  }
  g.average();
  return g;
}

}  // namespace sumo_driver
