// Multi-vehicle coordination: a ledger of the routes the navigator has set, as the predicted
// number of vehicles entering each edge per time bucket, and the delay those entries add to the
// next decisions at the edges' ends, so that vehicles stop herding onto one alternative.
//
// Contract
//   OccupancyLedger(capacity, options): per turn-graph node, the rate (vehicles per second) at
//   which vehicles can leave it (traffic::discharge_capacities: lanes, saturation flow, green).
//     book(route, entry_times)  a Booking: the vehicle's predicted entry of each later edge of
//                               its route (route[0] is the edge it is on), in bucket
//                               floor(time / options.bucket); not yet counted;
//     hold(b) / drop(b)         count / uncount b's entries not yet passed (hold twice or drop
//                               what is not held: InvalidArgument);
//     pass(b, edge)             uncounts (for good) the entries before the first entry of `edge`
//                               not yet passed: the vehicle has left those edges; and notes one
//                               booked entry of each edge up to `edge` not noted before;
//     load(v, bucket)           entries counted for node v in that bucket;
//     take_entries(v)           the booked entries of v that pass() noted since the last call;
//     set_background(v, rate)   the flow (vehicles per second) of the vehicles the ledger does
//                               not book, entering v (0 until set);
//     queue_delay(v, vehicles)  the mean delay (s) of `vehicles` arriving in one bucket at v's
//                               end: the incremental delay of the Highway Capacity Manual with
//                               the bucket as its analysis period T, capacity K = capacity(v) T
//                               vehicles and x = vehicles / K: T / 4 ((x - 1) + sqrt((x - 1)^2 +
//                               4 x / K)) (k = 0.5, I = 1). It grows smoothly below capacity and
//                               as T (x - 1) / 2 (a queue growing over the bucket) above it;
//     delay(v, load)            what `load` booked vehicles cost one more vehicle arriving with
//                               them and the background b = rate x T: its own added wait
//                               d(b + load + 1) - d(b + 1), plus options.externality x the wait
//                               it adds to the booked ones, load (d(b + load + 1) -
//                               d(b + load)), d = queue_delay(v, .); 0 for load 0;
//     delay_at(v, time)         delay(v, load(v, bucket of time));
//     peak_delay(v, from, to)   the largest delay_at over the buckets that meet [from, to].
//   Checked (InvalidArgument): options (bucket > 0, lookahead >= 0, externality >= 0; the
//   discharge options are discharge_capacities'), capacities finite and > 0, entry times finite
//   and as many as later edges, backgrounds finite and >= 0.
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
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/traffic/capacity.hpp"

namespace dynroute::navigate {

struct CoordinationOptions {
  bool enabled = false;
  double bucket = 60;      // s per time bucket (the queue delay's analysis period)
  double lookahead = 300;  // s ahead of now whose peak load the alternatives search sees
  double externality = 1;  // weight of the wait a vehicle adds to the vehicles booked with it
  traffic::DischargeOptions discharge;  // the edges' capacities
};

// One vehicle's predicted entries, in route order.
struct Booking {
  std::vector<std::pair<NodeId, std::int64_t>> entries;  // (edge, bucket)
  std::size_t passed = 0;  // entries before this index are behind the vehicle
  std::size_t noted = 0;   // entries before this index were noted as entered (take_entries)
  bool held = false;
};

class OccupancyLedger {
 public:
  explicit OccupancyLedger(NodeArray<double> capacity, CoordinationOptions options = {});

  Booking book(std::span<const NodeId> route, std::span<const double> entry_times) const;
  void hold(Booking& b);
  void drop(Booking& b);
  void pass(Booking& b, NodeId edge);

  std::int64_t bucket_of(double time) const noexcept {
    return static_cast<std::int64_t>(std::floor(time / o_.bucket));
  }
  std::uint32_t load(NodeId v, std::int64_t bucket) const noexcept;
  std::uint32_t take_entries(NodeId v) noexcept { return std::exchange(entered_[v], 0u); }
  void set_background(NodeId v, double vehicles_per_second);
  double queue_delay(NodeId v, double vehicles) const noexcept {
    const double k = capacity_[v] * o_.bucket, x = vehicles / k;
    return o_.bucket / 4 * ((x - 1) + std::sqrt((x - 1) * (x - 1) + 4 * x / k));
  }
  double delay(NodeId v, double load) const noexcept {
    if (load <= 0) return 0;
    const double background = background_[v] * o_.bucket, arrivals = background + load;
    const double one_more = queue_delay(v, arrivals + 1);
    return one_more - queue_delay(v, background + 1) +
           o_.externality * load * (one_more - queue_delay(v, arrivals));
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

  NodeArray<double> capacity_, background_;
  CoordinationOptions o_;
  NodeArray<std::vector<std::pair<std::int64_t, std::uint32_t>>> counts_;  // (bucket, vehicles)
  NodeArray<std::uint32_t> entered_;  // booked entries pass() noted, by node, since take_entries
  std::size_t total_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline OccupancyLedger::OccupancyLedger(NodeArray<double> capacity, CoordinationOptions options)
    : capacity_(std::move(capacity)), o_(options) {
  if (!(o_.bucket > 0) || !std::isfinite(o_.bucket) || !(o_.lookahead >= 0) ||
      !(o_.externality >= 0) || !std::isfinite(o_.externality)) {
    throw InvalidArgument("OccupancyLedger: need bucket > 0 (got " +
                          dynroute::detail::number_to_string(o_.bucket) + "), lookahead >= 0 (" +
                          dynroute::detail::number_to_string(o_.lookahead) +
                          ") and a finite externality >= 0 (" +
                          dynroute::detail::number_to_string(o_.externality) + ")");
  }
  for (std::uint32_t i = 0; i < capacity_.size(); ++i) {
    if (!(capacity_[NodeId(i)] > 0) || !std::isfinite(capacity_[NodeId(i)])) {
      throw InvalidArgument("OccupancyLedger: node " + std::to_string(i) + " has capacity " +
                            dynroute::detail::number_to_string(capacity_[NodeId(i)]) +
                            " vehicles per second (need a finite capacity > 0)");
    }
  }
  counts_.resize(capacity_.size());
  entered_.assign(capacity_.size(), 0);
  background_.assign(capacity_.size(), 0.0);
}

inline void OccupancyLedger::set_background(NodeId v, double vehicles_per_second) {
  if (!v.valid() || v.index() >= background_.size() || !std::isfinite(vehicles_per_second) ||
      vehicles_per_second < 0) {
    throw InvalidArgument("OccupancyLedger::set_background: node " + to_string(v) + " with flow " +
                          dynroute::detail::number_to_string(vehicles_per_second) +
                          " vehicles per second (need a node in range and a finite flow >= 0)");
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
  for (; b.noted <= upto; ++b.noted) ++entered_[b.entries[b.noted].first];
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
