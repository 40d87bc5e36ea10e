// PathPredictor: a route's travel time, each edge predicted by MarkovEdgeStates for the time the
// vehicle reaches it; a query object bound to one estimator that keeps what the routes of one
// decision, and the decisions of one interval, have in common.
//
// Contract
//   predict(edges, delays, start_offset, draws, seed): arrival-time aware, the clock starting
//   start_offset s after the end of the latest observed interval. The vehicle enters edge i after
//   start + sum over earlier edges of (delay + predicted mean) + delay_i, where delay_i is the
//   junction time and signal wait of the turn into edge i; at elapsed time t the edge lies in
//   the future interval 1 + floor(t / interval), its horizon (capped at 10^6 intervals). Returns
//   the sum of delays and means, and the sum of variances (edges taken as independent).
//   draws, if not empty, receives draws[s] = delays plus each edge's draw s at its horizon
//   (EdgeLaw::sample). Common random numbers: draw s of edge v depends on (v, s, seed) and its
//   law only, so routes sharing an edge share its draws and their difference is not blurred by
//   it; give each decision its own seed.
//   Reuse: each (edge, horizon)'s moments and law are computed once while the estimator is
//   unchanged (MarkovEdgeStates::version()), its draws once per seed and count; the cache is
//   emptied in O(entries) when the estimator changes. The results are bit for bit those of a
//   fresh PathPredictor (predict_path below).
//   Checked (InvalidArgument): delays matching the edges, finite and >= 0; the start offset
//   finite and >= 0; the edges' ids.
//   Not for several threads at once: one PathPredictor per thread, all on one estimator.
//   Complexity: a hash lookup per edge; on a miss O(K^3 log h), and O(S) for S draws.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/core/random.hpp"
#include "dynroute/traffic/markov.hpp"

namespace dynroute::traffic {

class PathPredictor {
 public:
  explicit PathPredictor(const MarkovEdgeStates& markov) : markov_(&markov) {}

  EdgePrediction predict(std::span<const NodeId> edges, std::span<const double> delays,
                         double start_offset = 0, std::span<double> draws = {},
                         std::uint64_t seed = 0);
  const MarkovEdgeStates& markov() const noexcept { return *markov_; }
  // (edge, horizon) pairs held, and those computed, since the estimator last changed.
  std::size_t cached() const noexcept { return entries_.size(); }

 private:
  struct Entry {
    EdgeOutlook outlook;
    std::size_t draws_at = 0, draws_count = 0;  // its draws in draws_, for draws_seed
    std::uint64_t draws_seed = 0;
  };
  static void check(std::span<const NodeId> edges, std::span<const double> delays,
                    double start_offset);
  Entry& entry(NodeId edge, int horizon);
  std::span<const double> edge_draws(Entry& e, NodeId edge, std::size_t count, std::uint64_t seed);

  const MarkovEdgeStates* markov_;
  std::uint64_t version_ = 0;
  std::unordered_map<std::uint64_t, std::uint32_t> index_;  // (edge, horizon) -> entries_
  std::vector<Entry> entries_;
  std::vector<double> draws_;
};

// One route's prediction with a PathPredictor of its own (nothing kept).
inline EdgePrediction predict_path(const MarkovEdgeStates& markov, std::span<const NodeId> edges,
                                   std::span<const double> delays, double start_offset = 0,
                                   std::span<double> draws = {}, std::uint64_t seed = 0) {
  return PathPredictor(markov).predict(edges, delays, start_offset, draws, seed);
}

// ---------------------------------------------------------------------------------------------
// Implementation

inline void PathPredictor::check(std::span<const NodeId> edges, std::span<const double> delays,
                                 double start_offset) {
  if (!delays.empty() && delays.size() != edges.size()) {
    throw InvalidArgument("PathPredictor::predict: " + std::to_string(edges.size()) +
                          " edges but " + std::to_string(delays.size()) + " delays");
  }
  if (!std::isfinite(start_offset) || start_offset < 0) {
    throw InvalidArgument("PathPredictor::predict: start offset " + std::to_string(start_offset) +
                          " must be finite and >= 0");
  }
  for (std::size_t i = 0; i < delays.size(); ++i) {
    if (!std::isfinite(delays[i]) || delays[i] < 0) {
      throw InvalidArgument("PathPredictor::predict: delay " + std::to_string(i) + " is " +
                            std::to_string(delays[i]) + "; delays must be finite and >= 0");
    }
  }
}

inline PathPredictor::Entry& PathPredictor::entry(NodeId edge, int horizon) {
  if (markov_->version() != version_) {
    index_.clear();
    entries_.clear();
    draws_.clear();
    version_ = markov_->version();
  }
  const std::uint64_t key =
      (std::uint64_t{edge.value()} << 21) | static_cast<std::uint64_t>(horizon);
  const auto at = index_.find(key);
  if (at != index_.end()) return entries_[at->second];
  entries_.push_back({markov_->outlook(edge, horizon)});  // checks the id before keeping a key
  index_.emplace(key, static_cast<std::uint32_t>(entries_.size() - 1));
  return entries_.back();
}

inline std::span<const double> PathPredictor::edge_draws(Entry& e, NodeId edge, std::size_t count,
                                                         std::uint64_t seed) {
  if (e.draws_count != count) {  // first draws of this entry, or another count: a new slot
    e.draws_at = draws_.size();
    e.draws_count = count;
    draws_.resize(draws_.size() + count);
    e.draws_seed = ~seed;
  }
  const std::span<double> slot(draws_.data() + e.draws_at, count);
  if (e.draws_seed != seed) {
    std::fill(slot.begin(), slot.end(), 0.0);
    const std::uint64_t key =
        dynroute::detail::splitmix64(seed ^ dynroute::detail::splitmix64(edge.value()));
    e.outlook.law.add_samples(key, 0.0, slot);
    e.draws_seed = seed;
  }
  return slot;
}

inline EdgePrediction PathPredictor::predict(std::span<const NodeId> edges,
                                             std::span<const double> delays, double start_offset,
                                             std::span<double> draws, std::uint64_t seed) {
  check(edges, delays, start_offset);
  std::fill(draws.begin(), draws.end(), 0.0);
  EdgePrediction total;
  double elapsed = start_offset;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const double delay = delays.empty() ? 0.0 : delays[i];
    elapsed += delay;
    constexpr double farthest = 1e6;  // intervals: a horizon that fits an int, P^h long mixed
    const int h = 1 + static_cast<int>(std::min(elapsed / markov_->interval(), farthest));
    Entry& e = entry(edges[i], h);
    total.mean += delay + e.outlook.moments.mean;
    total.variance += e.outlook.moments.variance;
    elapsed += e.outlook.moments.mean;
    if (draws.empty()) continue;
    const std::span<const double> own = edge_draws(e, edges[i], draws.size(), seed);
    for (std::size_t s = 0; s < draws.size(); ++s) draws[s] += delay + own[s];
  }
  return total;
}

}  // namespace dynroute::traffic
