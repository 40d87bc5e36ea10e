// Reader for SUMO's edge-based mean data (the file an <edgeData> additional writes): per interval
// and per edge, the travel time, speed and counts SUMO measured. Needs pugixml (dynroute::sumo).
//
// Contract
//   Keeps, for each <interval begin end> in file order and each normal edge of `net` listed in it:
//   traveltime and speed (-1 where SUMO wrote none: no vehicle was on the edge), density,
//   waitingTime, sampledSeconds, entered and left. Internal edges (ids starting with ':') are
//   skipped; attributes the record does not keep are ignored.
//   Checked, as ParseError naming file:line: malformed XML; a root other than <meandata>; an
//   interval without begin/end, with end <= begin, or starting before the previous one ended; an
//   interval id other than the first one's (one edgeData definition per file); an edge id that
//   `net` lacks or that appears twice in one interval; numbers that are not finite or are negative;
//   counts that are not non-negative integers.
//   Complexity: O(file size) plus a hash lookup per edge record.
#pragma once

#include <pugixml.hpp>

#include <optional>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/io/detail/xml_reader.hpp"
#include "dynroute/io/file.hpp"
#include "dynroute/road/road_network.hpp"

namespace dynroute::io {

// One edge over one interval, as SUMO measured it.
struct EdgeDataRecord {
  road::EdgeId edge;
  double travel_time = -1;  // s; -1: no vehicle on the edge in the interval
  double speed = -1;        // m/s; -1 likewise
  double density = 0;       // vehicles per km
  double waiting_time = 0;  // s, summed over vehicles
  double sampled_seconds = 0;
  std::uint32_t entered = 0;
  std::uint32_t left = 0;
};

struct EdgeDataInterval {
  double begin = 0;
  double end = 0;
  std::vector<EdgeDataRecord> edges;
};

struct EdgeDataSeries {
  std::string source;
  std::string id;  // the edgeData definition's id
  std::vector<EdgeDataInterval> intervals;
};

// Parses the text of an edgeData file whose edges belong to `net`; `source` names it in errors.
EdgeDataSeries parse_sumo_edgedata(const std::string& text, const std::string& source,
                                   const road::RoadNetwork& net);

DYNROUTE_FILE_ABI_BEGIN  // it calls read_file, whose body depends on DYNROUTE_WITH_ZLIB
    inline EdgeDataSeries
    read_sumo_edgedata(const std::string& path, const road::RoadNetwork& net) {
  return parse_sumo_edgedata(read_file(path), path, net);
}
DYNROUTE_FILE_ABI_END

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

class EdgeDataParser : XmlReader {
 public:
  EdgeDataParser(const std::string& text, const std::string& source, const road::RoadNetwork& net)
      : XmlReader(text, source), net_(net), seen_(net.edges.size(), 0) {}

  EdgeDataSeries run() {
    pugi::xml_document doc;
    load(doc);
    const pugi::xml_node root = this->root(doc, "meandata", "SUMO edgeData file");
    series_.source = source();
    for (pugi::xml_node interval : root.children("interval")) read_interval(interval);
    return std::move(series_);
  }

 private:
  // A number that must be >= 0 where present; `absent` where the attribute is not.
  double non_negative(pugi::xml_node node, const char* attr, double absent) const {
    if (!node.attribute(attr)) return absent;
    const double value = number(node, attr);
    if (value < 0) {
      fail(node, "<" + std::string(node.name()) + "> attribute " + attr + "='" +
                     node.attribute(attr).value() + "' is negative");
    }
    return value;
  }

  void read_interval(pugi::xml_node node) {
    EdgeDataInterval interval;
    interval.begin = number(node, "begin");
    interval.end = number(node, "end");
    if (!(interval.end > interval.begin)) {
      fail(node, "interval [" + std::string(node.attribute("begin").value()) + ", " +
                     node.attribute("end").value() + ") is empty or reversed");
    }
    if (!series_.intervals.empty() && interval.begin < series_.intervals.back().end) {
      fail(node, "interval begins at " + std::string(node.attribute("begin").value()) +
                     ", before the previous one ended at " +
                     std::to_string(series_.intervals.back().end));
    }
    const std::string id = node.attribute("id").value();
    if (series_.intervals.empty()) {
      series_.id = id;
    } else if (id != series_.id) {
      fail(node, "interval id '" + id + "' differs from the first interval's '" + series_.id +
                     "': one edgeData definition per file");
    }
    for (pugi::xml_node edge : node.children("edge")) {
      if (auto record = read_edge(edge)) interval.edges.push_back(*record);
    }
    for (const EdgeDataRecord& r : interval.edges) seen_[r.edge] = 0;
    series_.intervals.push_back(std::move(interval));
  }

  std::optional<EdgeDataRecord> read_edge(pugi::xml_node node) {
    const std::string id = required(node, "id");
    if (!id.empty() && id.front() == ':') return std::nullopt;  // internal edge
    const auto it = net_.edge_by_id.find(id);
    if (it == net_.edge_by_id.end()) {
      fail(node, "edge '" + id + "' is not in the network " + net_.source);
    }
    if (seen_[it->second] != 0) fail(node, "edge '" + id + "' appears twice in one interval");
    seen_[it->second] = 1;
    EdgeDataRecord r;
    r.edge = it->second;
    r.travel_time = non_negative(node, "traveltime", -1);
    r.speed = non_negative(node, "speed", -1);
    r.density = non_negative(node, "density", 0);
    r.waiting_time = non_negative(node, "waitingTime", 0);
    r.sampled_seconds = non_negative(node, "sampledSeconds", 0);
    r.entered = integer<std::uint32_t>(node, "entered", 0);
    r.left = integer<std::uint32_t>(node, "left", 0);
    return r;
  }

  const road::RoadNetwork& net_;
  IdVector<road::EdgeId, std::uint8_t> seen_;  // edges of the current interval
  EdgeDataSeries series_;
};

}  // namespace detail

inline EdgeDataSeries parse_sumo_edgedata(const std::string& text, const std::string& source,
                                          const road::RoadNetwork& net) {
  return detail::EdgeDataParser(text, source, net).run();
}

}  // namespace dynroute::io
