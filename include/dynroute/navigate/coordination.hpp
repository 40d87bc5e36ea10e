// Multi-vehicle coordination: a ledger of the routes the navigator has set, as the predicted
// number of vehicles entering each edge per time bucket, and the load-dependent delay those
// entries add to the next decisions, so that vehicles stop herding onto one alternative.
//
// Contract
//   OccupancyLedger(free_flow, capacity, options): per turn-graph node, its free-flow time (s)
//   and capacity (vehicles per second).
//     book(route, entry_times)  a Booking: the vehicle's predicted entry of each later edge of
//                               its route (route[0] is the edge it is on), in bucket
//                               floor(time / options.bucket); not yet counted;
//     hold(b) / drop(b)         count / uncount b's entries not yet passed (hold twice or drop
//                               what is not held: InvalidArgument);
//     pass(b, edge)             uncounts (for good) the entries before the first entry of `edge`
//                               not yet passed: the vehicle has left those edges;
//     load(v, bucket)           entries counted for node v in that bucket;
//     set_background(v, rate)   the flow (vehicles per second) the simulator last observed
//                               entering v, all vehicles (0 until set);
//     delay(v, load)            the delay the booked vehicles add on top of that flow, by the
//                               BPR function f(x) = free_flow(v) * alpha * (x / c)^beta with
//                               c = capacity(v) * bucket: f(background + load) - f(background),
//                               background = rate * bucket (so a booked vehicle costs more on an
//                               edge that is busy already);
//     delay_at(v, time)         delay(v, load(v, bucket of time));
//     peak_delay(v, from, to)   the largest delay_at over the buckets that meet [from, to].
//   lane_capacities(net, tg, options): per node, lanes * v / (v * headway + space), v its speed
//   limit: one vehicle per headway plus the time to cover its own length and gap; about 1760
//   vehicles per hour and lane at 50 km/h.
//   Checked (InvalidArgument): options (bucket > 0, alpha >= 0, beta >= 1, headway > 0,
//   space > 0), array sizes, capacities > 0, entry times finite and as many as later edges.
//   Complexity: book O(route); hold, drop, pass O(entries * entries per node and edge);
//   load O(buckets held on the node).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"

namespace dynroute::navigate {

struct CoordinationOptions {
  bool enabled = false;
  double bucket = 60;      // s per time bucket
  double alpha = 0.15;     // BPR coefficients (the Bureau of Public Roads' defaults)
  double beta = 4;         //
  double lookahead = 300;  // s ahead of now whose peak load the alternatives search sees
  double headway = 1.5;    // s, for lane_capacities
  double space = 7.5;      // m per vehicle (length and gap), for lane_capacities
};

// One vehicle's predicted entries, in route order.
struct Booking {
  std::vector<std::pair<NodeId, std::int64_t>> entries;  // (edge, bucket)
  std::size_t passed = 0;  // entries before this index are behind the vehicle
  bool held = false;
};

class OccupancyLedger {
 public:
  OccupancyLedger(NodeArray<double> free_flow, NodeArray<double> capacity,
                  CoordinationOptions options = {});

  Booking book(std::span<const NodeId> route, std::span<const double> entry_times) const;
  void hold(Booking& b);
  void drop(Booking& b);
  void pass(Booking& b, NodeId edge);

  std::int64_t bucket_of(double time) const noexcept {
    return static_cast<std::int64_t>(std::floor(time / o_.bucket));
  }
  std::uint32_t load(NodeId v, std::int64_t bucket) const noexcept;
  void set_background(NodeId v, double vehicles_per_second);
  double delay(NodeId v, double load) const noexcept {
    if (load <= 0) return 0;
    const double c = capacity_[v] * o_.bucket, background = background_[v] * o_.bucket;
    const auto bpr = [&](double x) { return free_flow_[v] * o_.alpha * std::pow(x / c, o_.beta); };
    return bpr(background + load) - bpr(background);
  }
  double delay_at(NodeId v, double time) const noexcept {
    return delay(v, load(v, bucket_of(time)));
  }
  double peak_delay(NodeId v, double from, double to) const noexcept;
  // Entries counted in all (for checks and statistics).
  std::size_t total() const noexcept { return total_; }
  const CoordinationOptions& options() const noexcept { return o_; }

 private:
  void count(NodeId v, std::int64_t bucket, int change);

  NodeArray<double> free_flow_, capacity_, background_;
  CoordinationOptions o_;
  NodeArray<std::vector<std::pair<std::int64_t, std::uint32_t>>> counts_;  // (bucket, vehicles)
  std::size_t total_ = 0;
};

inline NodeArray<double> lane_capacities(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                         const CoordinationOptions& o = {}) {
  if (!(o.headway > 0) || !(o.space > 0)) {
    throw InvalidArgument("lane_capacities: headway " + std::to_string(o.headway) +
                          " s and space " + std::to_string(o.space) + " m must be > 0");
  }
  NodeArray<double> capacity(tg.graph.num_nodes());
  for (std::uint32_t i = 0; i < tg.graph.num_nodes(); ++i) {
    const road::EdgeId e = tg.edge[NodeId(i)];
    const double speed = net.edge_speed(e, tg.classes);
    const double lanes = std::max<std::uint32_t>(1, net.edges[e].lane_count);
    capacity[NodeId(i)] = lanes * speed / (speed * o.headway + o.space);
  }
  return capacity;
}

// ---------------------------------------------------------------------------------------------
// Implementation

inline OccupancyLedger::OccupancyLedger(NodeArray<double> free_flow, NodeArray<double> capacity,
                                        CoordinationOptions options)
    : free_flow_(std::move(free_flow)), capacity_(std::move(capacity)), o_(options) {
  if (!(o_.bucket > 0) || !(o_.alpha >= 0) || !(o_.beta >= 1) || !(o_.lookahead >= 0)) {
    throw InvalidArgument("OccupancyLedger: need bucket > 0 (got " + std::to_string(o_.bucket) +
                          "), alpha >= 0 (" + std::to_string(o_.alpha) + "), beta >= 1 (" +
                          std::to_string(o_.beta) + ") and lookahead >= 0");
  }
  if (free_flow_.size() != capacity_.size()) {
    throw InvalidArgument("OccupancyLedger: " + std::to_string(free_flow_.size()) +
                          " free-flow times but " + std::to_string(capacity_.size()) +
                          " capacities");
  }
  for (std::uint32_t i = 0; i < capacity_.size(); ++i) {
    if (!(capacity_[NodeId(i)] > 0) || !(free_flow_[NodeId(i)] >= 0)) {
      throw InvalidArgument("OccupancyLedger: node " + std::to_string(i) + " has capacity " +
                            std::to_string(capacity_[NodeId(i)]) + " and free-flow time " +
                            std::to_string(free_flow_[NodeId(i)]) +
                            " (need capacity > 0, time >= 0)");
    }
  }
  counts_.resize(capacity_.size());
  background_.assign(capacity_.size(), 0.0);
}

inline void OccupancyLedger::set_background(NodeId v, double vehicles_per_second) {
  if (!v.valid() || v.index() >= background_.size() || !std::isfinite(vehicles_per_second) ||
      vehicles_per_second < 0) {
    throw InvalidArgument("OccupancyLedger::set_background: node " +
                          std::to_string(v.valid() ? v.value() : 0) + " with flow " +
                          std::to_string(vehicles_per_second) +
                          " (need a node in range and a finite flow >= 0)");
  }
  background_[v] = vehicles_per_second;
}

inline Booking OccupancyLedger::book(std::span<const NodeId> route,
                                     std::span<const double> entry_times) const {
  if (route.empty() || entry_times.size() + 1 != route.size()) {
    throw InvalidArgument("OccupancyLedger::book: " + std::to_string(entry_times.size()) +
                          " entry times for a route of " + std::to_string(route.size()) +
                          " edges (need one per edge after the first)");
  }
  Booking b;
  b.entries.reserve(entry_times.size());
  for (std::size_t i = 0; i < entry_times.size(); ++i) {
    const NodeId v = route[i + 1];
    if (!v.valid() || v.index() >= counts_.size() || !std::isfinite(entry_times[i])) {
      throw InvalidArgument("OccupancyLedger::book: entry " + std::to_string(i) +
                            " has an edge out of range or a non-finite time");
    }
    b.entries.emplace_back(v, bucket_of(entry_times[i]));
  }
  return b;
}

inline void OccupancyLedger::hold(Booking& b) {
  if (b.held) throw InvalidArgument("OccupancyLedger::hold: the booking is held already");
  for (std::size_t i = b.passed; i < b.entries.size(); ++i) {
    count(b.entries[i].first, b.entries[i].second, +1);
  }
  b.held = true;
}

inline void OccupancyLedger::drop(Booking& b) {
  if (!b.held) throw InvalidArgument("OccupancyLedger::drop: the booking is not held");
  for (std::size_t i = b.passed; i < b.entries.size(); ++i) {
    count(b.entries[i].first, b.entries[i].second, -1);
  }
  b.held = false;
}

inline void OccupancyLedger::pass(Booking& b, NodeId edge) {
  const auto first = b.entries.begin() + static_cast<std::ptrdiff_t>(b.passed);
  const auto at = std::find_if(first, b.entries.end(),
                               [edge](const auto& entry) { return entry.first == edge; });
  if (at == b.entries.end()) return;  // not on the booked route: nothing is known to be behind
  const auto upto = static_cast<std::size_t>(at - b.entries.begin());
  if (b.held) {
    for (std::size_t i = b.passed; i < upto; ++i) {
      count(b.entries[i].first, b.entries[i].second, -1);
    }
  }
  b.passed = upto;
}

inline std::uint32_t OccupancyLedger::load(NodeId v, std::int64_t bucket) const noexcept {
  for (const auto& [b, vehicles] : counts_[v]) {
    if (b == bucket) return vehicles;
  }
  return 0;
}

inline double OccupancyLedger::peak_delay(NodeId v, double from, double to) const noexcept {
  const std::int64_t first = bucket_of(from), last = bucket_of(to);
  std::uint32_t peak = 0;
  for (const auto& [b, vehicles] : counts_[v]) {
    if (b >= first && b <= last) peak = std::max(peak, vehicles);
  }
  return peak == 0 ? 0.0 : delay(v, peak);
}

inline void OccupancyLedger::count(NodeId v, std::int64_t bucket, int change) {
  auto& buckets = counts_[v];
  const auto it = std::find_if(buckets.begin(), buckets.end(),
                               [bucket](const auto& entry) { return entry.first == bucket; });
  if (change > 0) {
    if (it == buckets.end()) {
      buckets.emplace_back(bucket, 1);
    } else {
      ++it->second;
    }
    ++total_;
    return;
  }
  if (it == buckets.end() || it->second == 0) {
    throw InvalidArgument("OccupancyLedger: node " + to_string(v) + " bucket " +
                          std::to_string(bucket) + " released more often than booked");
  }
  --total_;
  if (--it->second == 0) {
    *it = buckets.back();
    buckets.pop_back();
  }
}

}  // namespace dynroute::navigate
