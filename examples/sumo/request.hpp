// The paper's request experiment (its Table 5): a share of the vehicles, drawn with the seed, keep
// their departure time but all travel from one edge to another. dynroute-sumo rewrites the demand
// for them (each becomes a <trip> from FROM to TO, routed by SUMO at insertion) into the output
// directory and runs SUMO on the rewritten files; the requested vehicles are controlled in every
// mode that controls vehicles. The same rewrite cuts a demand short (--demand-until).
#pragma once

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/io/file.hpp"
#include "dynroute/road/road_network.hpp"

namespace sumo_driver {

struct Request {
  std::string from, to;  // SUMO edge ids
  double share = 0;      // of the vehicles in the time window, in (0, 1]
};

// Parses "FROM_EDGE:TO_EDGE:SHARE" (edge ids may not contain ':'; SUMO's internal edges do, and
// no vehicle departs on one). Both edges must be in `net` and the share in (0, 1].
inline Request parse_request(const std::string& text, const dynroute::road::RoadNetwork& net) {
  const std::size_t first = text.find(':');
  const std::size_t last = text.rfind(':');
  if (first == std::string::npos || first == last) {
    throw dynroute::Error("--request '" + text + "': expected FROM_EDGE:TO_EDGE:SHARE");
  }
  Request r{text.substr(0, first), text.substr(first + 1, last - first - 1), 0};
  const std::string share = text.substr(last + 1);
  std::size_t used = 0;
  try {
    r.share = std::stod(share, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != share.size() || share.empty() || !(r.share > 0 && r.share <= 1)) {
    throw dynroute::Error("--request '" + text + "': share '" + share +
                          "' is not a number in (0, 1]");
  }
  for (const std::string& edge : {r.from, r.to}) {
    if (net.edge_by_id.count(edge) == 0) {
      throw dynroute::Error("--request '" + text + "': the net has no edge '" + edge + "'");
    }
  }
  return r;
}

// round(share * vehicles) of them (at least one), drawn with the seed, independently of the
// controlled vehicles' draw.
inline std::unordered_set<std::string> draw_requested(const std::vector<std::string>& vehicles,
                                                      double share, std::uint64_t seed) {
  std::vector<std::string> order = vehicles;
  std::mt19937_64 rng(seed ^ 0x5eedf00dULL);
  std::shuffle(order.begin(), order.end(), rng);
  const auto wanted = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(share * static_cast<double>(vehicles.size()))));
  order.resize(std::min(order.size(), wanted));
  return {order.begin(), order.end()};
}

namespace detail {

// A <trip> in place of `element` (a <vehicle> or <trip>): the same id, type, departure and
// departure speed, from r.from to r.to, on the best lane (the original lane may not exist there).
inline void replace_with_trip(pugi::xml_node element, const Request& r) {
  pugi::xml_node trip = element.parent().insert_child_before("trip", element);
  for (const char* kept : {"id", "type", "depart", "departSpeed", "color"}) {
    if (const pugi::xml_attribute a = element.attribute(kept)) {
      trip.append_attribute(kept) = a.value();
    }
  }
  trip.append_attribute("departLane") = "best";
  trip.append_attribute("from") = r.from.c_str();
  trip.append_attribute("to") = r.to.c_str();
  element.parent().remove_child(element);
}

}  // namespace detail

// How the demand is rewritten: the requested vehicles get the request's origin and destination,
// and vehicles departing at or after `until` are dropped (a scenario's first half hour, say).
struct DemandRewrite {
  std::unordered_set<std::string> requested;
  Request request;
  double until = INFINITY;
};

// Writes each route file, rewritten, into `dir` (named rewritten.FILE, one per input file,
// uncompressed) and returns the new paths. A requested id that no file holds is an error: the draw
// came from these files.
inline std::vector<std::filesystem::path> rewrite_demand(
    const std::vector<std::filesystem::path>& route_files, const DemandRewrite& rewrite,
    const std::filesystem::path& dir) {
  const auto& requested = rewrite.requested;
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;
  std::size_t rewritten = 0;
  for (const std::filesystem::path& file : route_files) {
    pugi::xml_document doc;
    const std::string text = dynroute::io::read_file(file.string());
    if (!doc.load_buffer(text.data(), text.size())) {
      throw dynroute::ParseError(file.string(), 0, "not XML");
    }
    std::vector<pugi::xml_node> hits, late;
    for (pugi::xml_node v : doc.child("routes").children()) {
      const std::string name = v.name();
      if (name != "vehicle" && name != "trip") continue;
      if (v.attribute("depart").as_double(0) >= rewrite.until) {
        late.push_back(v);
      } else if (requested.count(v.attribute("id").value())) {
        hits.push_back(v);
      }
    }
    for (pugi::xml_node v : hits) detail::replace_with_trip(v, rewrite.request);
    for (pugi::xml_node v : late) v.parent().remove_child(v);
    rewritten += hits.size();
    std::string stem = file.filename().string();
    if (stem.size() > 3 && stem.substr(stem.size() - 3) == ".gz") stem.resize(stem.size() - 3);
    written.push_back(dir / ("rewritten." + stem));
    if (!doc.save_file(written.back().c_str())) {
      throw dynroute::Error("dynroute-sumo: cannot write " + written.back().string());
    }
  }
  if (rewritten != requested.size()) {
    throw dynroute::Error("dynroute-sumo: found " + std::to_string(rewritten) + " of the " +
                          std::to_string(requested.size()) + " requested vehicles in the demand");
  }
  return written;
}

}  // namespace sumo_driver
