// MarkovEdgeStates: a Markov chain over the congestion state of every edge, learnt online, and the
// predictive distribution of each edge's travel time h intervals ahead.
//
// Contract
//   State. An observed edge's congestion is r = ln(travel time / free-flow time); K - 1 increasing
//   thresholds on r cut it into K states (default K = 4 at 0.2, 0.7, 1.6: free, slowed, congested
//   and jammed, cut at 1.22, 2 and 5 times free flow; docs/prediction.md compares K = 2 to 8). An
//   interval without a measured travel time (no vehicle on the edge) is state 0, free flow.
//   Chain. Transitions between consecutive observations are counted per edge and per edge class
//   (the first observation of an edge counts none). Class matrices have a symmetric Dirichlet
//   prior alpha; an edge's matrix shrinks toward its class's with strength beta (pseudo-counts):
//     P_class[i][j] = (N_class[i][j] + alpha) / (N_class[i] + K alpha), or [i == j] while the
//                     class has seen no transition out of state i (no evidence of change: before
//                     the first observations every edge is predicted at free flow, not at a mix
//                     of all states, which put routes at 3.5 x their free-flow time)
//     P_edge[i][j]  = (n_edge[i][j] + beta P_class[i][j]) / (n_edge[i] + beta)
//   State laws. Per edge and state, from the observations with vehicles entering (what a driver who
//   enters the edge meets; an observation whose `entered` is unknown counts): the mean and variance
//   of the travel time, and the mean and mean absolute deviation of r. An edge with fewer than
//   min_edge_samples samples in a state borrows its class's (as ratios to free flow); a class
//   without them uses the state's range (centre of its r interval, spread 0.3).
//   Prediction. pi_h = e_s P^h from the current state s (an edge never observed: state 0).
//     expected_time(v, h): the mixture's mean and variance in seconds (what sums along a path);
//     forecast(v, h): the mixture of Laplace laws on r (location, spread) in seconds: its median,
//     its 10 % and 90 % quantiles (an 80 % predictive interval), and a point forecast, the centre
//     of the densest window of +- point_window on r among the median and the state locations
//     (0: the median). The median minimises the mean absolute error; when the law is spread over
//     distant states the window's centre lands where most of it is, which keeps the typical
//     (median) error small as well (docs/prediction.md).
//     outlook(v, h): both from one prediction.
//   predict_path(edges, delays, start): arrival-time aware, the clock starting at the end of the
//   latest observed interval. The vehicle enters edge i after start + sum over earlier edges of
//   (delay + predicted mean) + delay_i, where delay_i is the junction time and signal wait of the
//   turn into edge i; at elapsed time t the edge lies in the future interval 1 + floor(t /
//   interval), its horizon. Returns the sum of delays and means, and the sum of variances (edges
//   taken as independent); optionally route draws (common random numbers, see the declaration).
//   Self-calibration of the spreads: before a sample joins the laws it is scored: was it inside
//   the 80 % interval forecast one interval ago? Every spread widens by a step of
//   calibration_rate on the log scale while more than 20 % fall outside, narrows while fewer do.
//   Edge classes are the caller's (default: one class); edge_classes(net, tg) groups edges by speed
//   limit, lane count and whether a traffic light ends them.
//   Checked (InvalidArgument): 2 <= K <= 8, thresholds finite and increasing, alpha finite and > 0,
//   beta finite and >= 0, interval finite and > 0, min_edge_samples >= 1, calibration_rate and
//   point_window finite and >= 0, free-flow times finite and > 0, class ids matching the edges,
//   node ids, states, h >= 0, observation values finite; predict_path's delays matching the edges,
//   finite and >= 0, and its start offset finite and >= 0 (horizons are capped at 10^6 intervals).
//   Complexity: observe O(K) (one transition row and K Laplace CDFs for the calibration);
//   expected_time O(K^3 log h); forecast adds three 48-step bisections over K components; K x K
//   matrices on the stack (no allocation per prediction).
//   Reference: the Markov state model of DynamicRouteGPT ("Real-Time Information Acquisition"),
//   with the Dirichlet prior, shrinkage and per-state laws added; docs/prediction.md measures it
//   against last value, SUMO's smoothing, the running mean and free flow.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/core/random.hpp"
#include "dynroute/traffic/edge_law.hpp"
#include "dynroute/traffic/markov_types.hpp"
#include "dynroute/traffic/observation.hpp"

namespace dynroute::traffic {

class MarkovEdgeStates {
 public:
  // free_time[v]: free-flow time of edge v (turn-graph node v); edge_class[v]: its class id.
  MarkovEdgeStates(std::vector<double> free_time, std::vector<std::uint32_t> edge_class,
                   MarkovOptions options = {});
  // Every edge in one class.
  explicit MarkovEdgeStates(std::vector<double> free_time, MarkovOptions options = {})
      : MarkovEdgeStates(free_time, std::vector<std::uint32_t>(free_time.size(), 0),
                         std::move(options)) {}

  // The state of a log ratio r = ln(travel time / free-flow time).
  int state_of(double log_ratio) const noexcept;
  // One interval's observation of edge v: counts the transition from its last state and, when a
  // travel time was measured with vehicles entering, adds it to the state's law.
  void observe(NodeId v, const EdgeObservation& obs);
  // Sets the current state without counting a transition (e.g. at start-up).
  void set_state(NodeId v, int state);

  // The current state; -1 for an edge never observed.
  int state(NodeId v) const;
  StateMatrix transition_matrix(NodeId v) const;
  StateMatrix class_matrix(std::uint32_t c) const;
  // pi P^h from the edge's current state, or from `from` when it is >= 0.
  StateVector predict(NodeId v, int h, int from = -1) const;
  EdgePrediction expected_time(NodeId v, int h) const;
  EdgeForecast forecast(NodeId v, int h) const;
  EdgeLaw edge_law(NodeId v, int h) const;
  // Mean and variance of the travel time in one state of the edge (with the class fallback).
  EdgePrediction state_time(NodeId v, int state) const;

  // An edge's moments and law h intervals ahead, from one prediction.
  EdgeOutlook outlook(NodeId v, int h) const;
  // draws, if not empty, receives draws[s] = one draw of the route's time (delays plus edges, each
  // edge at its horizon). Common random numbers: draw s of edge v depends on (v, s, seed) only,
  // so routes sharing an edge share its draws and their difference is not blurred by it.
  EdgePrediction predict_path(std::span<const NodeId> edges, std::span<const double> delays,
                              double start_offset = 0, std::span<double> draws = {},
                              std::uint64_t seed = 0) const;

  std::size_t num_edges() const noexcept { return free_time_.size(); }
  int num_states() const noexcept { return k_; }
  double interval() const noexcept { return o_.interval; }
  double free_time(NodeId v) const { return free_time_[checked(v, "free_time")]; }
  std::uint64_t transitions(NodeId v) const { return edge_total_[checked(v, "transitions")]; }

 private:
  // The samples of one state: travel time (or ratio to free flow, for classes) and log ratio.
  struct StateMoments {
    double count = 0;
    double mean = 0, m2 = 0;              // Welford
    double log_mean = 0, log_spread = 0;  // mean and mean absolute deviation of r
    void add(double value, double log_ratio);
  };
  // One state's law on one edge, in seconds and in r; and in r alone.
  struct StateLaw {
    double mean, variance, log_location, log_spread;
  };
  struct LogLaw {
    double location, spread;
  };
  static constexpr double min_log_spread = 0.02, unseen_log_spread = 0.3;

  std::size_t cell(std::size_t owner, int i, int j) const noexcept {
    return (owner * static_cast<std::size_t>(k_) + static_cast<std::size_t>(i)) *
               static_cast<std::size_t>(k_) +
           static_cast<std::size_t>(j);
  }
  std::size_t slot(std::size_t owner, int state) const noexcept {
    return owner * static_cast<std::size_t>(k_) + static_cast<std::size_t>(state);
  }
  std::size_t checked(NodeId v, const char* where) const;
  void check_state(int state, const char* where) const;
  StateLaw law(std::size_t edge, int state) const;
  LogLaw log_law(std::size_t edge, int state) const;
  const StateMoments* law_source(std::size_t edge, int state, bool& own) const;
  double unseen_location(int state) const;
  void class_row(std::uint32_t c, int from, double* row) const;
  void transition_row(std::size_t edge, int from, double* row) const;
  EdgeLaw law_of(std::size_t edge, const StateVector& pi) const;
  EdgePrediction moments(std::size_t edge, const StateVector& pi) const;
  void calibrate_spread(std::size_t edge, double log_ratio);
  // x <- x P^h by repeated squaring: O(K^3 log h).
  template <class M, class V>
  static void power_apply(V& x, const StateMatrix& p, int h) {
    M base = p;
    for (int e = h;;) {
      if (e & 1) x = (x * base).eval();
      e >>= 1;
      if (e == 0) break;
      base = (base * base).eval();
    }
  }

  MarkovOptions o_;
  int k_;
  std::uint32_t classes_ = 1;
  std::vector<double> free_time_;
  std::vector<std::uint32_t> class_of_;
  std::vector<double> edge_counts_;   // edges x K x K
  std::vector<double> class_counts_;  // classes x K x K
  std::vector<std::uint64_t> edge_total_;
  std::vector<int> current_;                 // -1: never observed
  std::vector<StateMoments> edge_moments_;   // edges x K, travel times in s
  std::vector<StateMoments> class_moments_;  // classes x K, ratios to free flow
  double log_widening_ = 0;                  // of every spread, learnt by calibrate_spread
  double widening_ = 1;                      // exp(log_widening_)
  double widen_up_ = 1, widen_down_ = 1;     // its factors after a sample outside / inside
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline void MarkovEdgeStates::StateMoments::add(double value, double log_ratio) {
  count += 1;
  const double step = 1.0 / count;
  const double d = value - mean;
  mean += d * step;
  m2 += d * (value - mean);
  log_mean += (log_ratio - log_mean) * step;
  log_spread += (std::abs(log_ratio - log_mean) - log_spread) * step;
}

inline MarkovEdgeStates::MarkovEdgeStates(std::vector<double> free_time,
                                          std::vector<std::uint32_t> edge_class,
                                          MarkovOptions options)
    : o_(std::move(options)),
      k_(static_cast<int>(o_.thresholds.size()) + 1),
      free_time_(std::move(free_time)),
      class_of_(std::move(edge_class)) {
  check(o_);
  if (class_of_.size() != free_time_.size()) {
    throw InvalidArgument("MarkovEdgeStates: " + std::to_string(free_time_.size()) + " edges but " +
                          std::to_string(class_of_.size()) + " class ids");
  }
  for (std::size_t v = 0; v < free_time_.size(); ++v) {
    if (!(free_time_[v] > 0) || !std::isfinite(free_time_[v])) {
      throw InvalidArgument("MarkovEdgeStates: edge " + std::to_string(v) + " has free-flow time " +
                            std::to_string(free_time_[v]) + "; need a finite time > 0");
    }
    classes_ = std::max(classes_, class_of_[v] + 1);
  }
  const std::size_t n = free_time_.size(), kk = static_cast<std::size_t>(k_ * k_);
  edge_counts_.assign(n * kk, 0.0);
  class_counts_.assign(classes_ * kk, 0.0);
  edge_total_.assign(n, 0);
  current_.assign(n, -1);
  edge_moments_.assign(n * static_cast<std::size_t>(k_), {});
  class_moments_.assign(classes_ * static_cast<std::size_t>(k_), {});
  widen_up_ = std::exp(0.8 * o_.calibration_rate);
  widen_down_ = std::exp(-0.2 * o_.calibration_rate);
}

inline std::size_t MarkovEdgeStates::checked(NodeId v, const char* where) const {
  if (!v.valid() || v.index() >= free_time_.size()) {
    throw InvalidArgument(std::string("MarkovEdgeStates::") + where + ": edge " + to_string(v) +
                          " is out of range: " + std::to_string(free_time_.size()) + " edges");
  }
  return v.index();
}

inline void MarkovEdgeStates::check_state(int state, const char* where) const {
  if (state < 0 || state >= k_) {
    throw InvalidArgument(std::string("MarkovEdgeStates::") + where + ": state " +
                          std::to_string(state) + " is outside [0, " + std::to_string(k_) + ")");
  }
}

inline int MarkovEdgeStates::state_of(double log_ratio) const noexcept {
  int state = 0;
  while (state < k_ - 1 && log_ratio >= o_.thresholds[static_cast<std::size_t>(state)]) ++state;
  return state;
}

inline void MarkovEdgeStates::set_state(NodeId v, int state) {
  const std::size_t e = checked(v, "set_state");
  check_state(state, "set_state");
  current_[e] = state;
}

inline int MarkovEdgeStates::state(NodeId v) const { return current_[checked(v, "state")]; }

inline void MarkovEdgeStates::observe(NodeId v, const EdgeObservation& obs) {
  const std::size_t e = checked(v, "observe");
  check_observation(obs, "MarkovEdgeStates::observe", v);
  const bool measured = obs.travel_time > 0;
  const double log_ratio = measured ? std::log(obs.travel_time / free_time_[e]) : 0.0;
  const int next = measured ? state_of(log_ratio) : 0;
  const bool sample = measured && obs.entered != 0;
  if (sample && current_[e] >= 0 && o_.calibration_rate > 0) calibrate_spread(e, log_ratio);
  const std::uint32_t c = class_of_[e];
  if (current_[e] >= 0) {
    edge_counts_[cell(e, current_[e], next)] += 1;
    class_counts_[cell(c, current_[e], next)] += 1;
    ++edge_total_[e];
  }
  current_[e] = next;
  if (sample) {
    edge_moments_[slot(e, next)].add(obs.travel_time, log_ratio);
    class_moments_[slot(c, next)].add(obs.travel_time / free_time_[e], log_ratio);
  }
}

inline StateMatrix MarkovEdgeStates::class_matrix(std::uint32_t c) const {
  if (c >= classes_) {
    throw InvalidArgument("MarkovEdgeStates::class_matrix: class " + std::to_string(c) +
                          " is out of range: " + std::to_string(classes_) + " classes");
  }
  StateMatrix p(k_, k_);
  double row[max_markov_states];
  for (int i = 0; i < k_; ++i) {
    class_row(c, i, row);
    for (int j = 0; j < k_; ++j) p(i, j) = row[j];
  }
  return p;
}

// Row `from` of class c's matrix, each entry as the contract's P_class[from][j].
inline void MarkovEdgeStates::class_row(std::uint32_t c, int from, double* row) const {
  double total = 0;
  for (int j = 0; j < k_; ++j) total += class_counts_[cell(c, from, j)];
  if (total == 0) {  // no evidence of change: the state persists
    for (int j = 0; j < k_; ++j) row[j] = j == from ? 1.0 : 0.0;
    return;
  }
  const double scale = 1.0 / (total + k_ * o_.alpha);
  for (int j = 0; j < k_; ++j) row[j] = (class_counts_[cell(c, from, j)] + o_.alpha) * scale;
}

// Row `from` of the edge's matrix, each entry as the contract's P_edge[from][j].
inline void MarkovEdgeStates::transition_row(std::size_t e, int from, double* row) const {
  class_row(class_of_[e], from, row);
  double total = 0;
  for (int j = 0; j < k_; ++j) total += edge_counts_[cell(e, from, j)];
  if (total + o_.beta == 0) return;
  const double scale = 1.0 / (total + o_.beta);
  for (int j = 0; j < k_; ++j) row[j] = (edge_counts_[cell(e, from, j)] + o_.beta * row[j]) * scale;
}

inline StateMatrix MarkovEdgeStates::transition_matrix(NodeId v) const {
  const std::size_t e = checked(v, "transition_matrix");
  StateMatrix p(k_, k_);
  double row[max_markov_states];
  for (int i = 0; i < k_; ++i) {
    transition_row(e, i, row);
    for (int j = 0; j < k_; ++j) p(i, j) = row[j];
  }
  return p;
}

inline StateVector MarkovEdgeStates::predict(NodeId v, int h, int from) const {
  const std::size_t e = checked(v, "predict");
  if (h < 0) throw InvalidArgument("MarkovEdgeStates::predict: h " + std::to_string(h) + " < 0");
  if (from != -1) check_state(from, "predict");
  StateVector pi = StateVector::Zero(k_);
  pi(from >= 0 ? from : std::max(current_[e], 0)) = 1.0;
  if (h == 0) return pi;
  const StateMatrix p = transition_matrix(v);
  if (k_ == 4) {  // the default: fixed-size Eigen types, unrolled
    Eigen::RowVector4d x = pi;
    power_apply<Eigen::Matrix4d>(x, p, h);
    return x;
  }
  power_apply<StateMatrix>(pi, p, h);
  return pi;
}

// The samples a state's law comes from: the edge's own, else its class's (ratios to free flow),
// else none (nullptr); `own` says which.
inline const MarkovEdgeStates::StateMoments* MarkovEdgeStates::law_source(std::size_t e, int state,
                                                                          bool& own) const {
  const StateMoments& edge = edge_moments_[slot(e, state)];
  own = edge.count >= o_.min_edge_samples;
  if (own) return &edge;
  const StateMoments& cls = class_moments_[slot(class_of_[e], state)];
  return cls.count >= o_.min_edge_samples ? &cls : nullptr;
}

inline MarkovEdgeStates::StateLaw MarkovEdgeStates::law(std::size_t e, int state) const {
  bool own = false;
  const StateMoments* m = law_source(e, state, own);
  const double free = free_time_[e];
  if (m == nullptr) {
    const double location = unseen_location(state);
    const double mean = free * std::exp(location);
    return {mean, mean * mean * unseen_log_spread * unseen_log_spread, location, unseen_log_spread};
  }
  const double scale = own ? 1.0 : free;  // a class's samples are ratios to free flow
  const double variance = m->count >= 2 ? m->m2 / (m->count - 1) : 0.0;
  return {scale * m->mean, scale * scale * variance, m->log_mean,
          std::max(m->log_spread, min_log_spread)};
}

// law(edge, state)'s location and spread on r, without its moments in seconds.
inline MarkovEdgeStates::LogLaw MarkovEdgeStates::log_law(std::size_t e, int state) const {
  bool own = false;
  const StateMoments* m = law_source(e, state, own);
  if (m == nullptr) return {unseen_location(state), unseen_log_spread};
  return {m->log_mean, std::max(m->log_spread, min_log_spread)};
}

// A state nothing was seen in: the centre of its interval on r.
inline double MarkovEdgeStates::unseen_location(int state) const {
  const auto& t = o_.thresholds;
  const std::size_t s = static_cast<std::size_t>(state);
  return state == 0        ? std::min(0.0, t[0] - 0.05)
         : state == k_ - 1 ? t[s - 1] + 0.5
                           : 0.5 * (t[s - 1] + t[s]);
}

inline EdgePrediction MarkovEdgeStates::state_time(NodeId v, int state) const {
  const std::size_t e = checked(v, "state_time");
  check_state(state, "state_time");
  const StateLaw l = law(e, state);
  return {l.mean, l.variance};
}

inline EdgePrediction MarkovEdgeStates::moments(std::size_t e, const StateVector& pi) const {
  double mean = 0, second = 0;
  for (int i = 0; i < k_; ++i) {
    const StateLaw l = law(e, i);
    mean += pi(i) * l.mean;
    second += pi(i) * (l.variance + l.mean * l.mean);
  }
  return {mean, std::max(0.0, second - mean * mean)};
}

inline EdgePrediction MarkovEdgeStates::expected_time(NodeId v, int h) const {
  return moments(v.index(), predict(v, h));
}

inline EdgeLaw MarkovEdgeStates::law_of(std::size_t e, const StateVector& pi) const {
  EdgeLaw out;
  out.states = k_;
  out.free_time = free_time_[e];
  const double widen = widening_;
  for (int i = 0; i < k_; ++i) {
    const LogLaw l = log_law(e, i);
    out.weight[i] = pi(i);
    out.location[i] = l.location;
    out.spread[i] = l.spread * widen;
  }
  return out;
}

inline EdgeLaw MarkovEdgeStates::edge_law(NodeId v, int h) const {
  return law_of(v.index(), predict(v, h));
}

inline EdgeOutlook MarkovEdgeStates::outlook(NodeId v, int h) const {
  const std::size_t e = checked(v, "outlook");
  const StateVector pi = predict(v, h);
  return {moments(e, pi), law_of(e, pi)};
}

// Before a sample joins the laws: was it inside the 80 % interval forecast one interval ago?
// Widens the spreads while more than 20 % fall outside, narrows them while fewer do.
inline void MarkovEdgeStates::calibrate_spread(std::size_t e, double log_ratio) {
  // law_of(e, row).cdf_log_ratio(log_ratio), without building the law: this runs for every
  // sample of every observation (through law_of it cost 25 % more in BM_MarkovUpdateAllEdges).
  double weight[max_markov_states];
  transition_row(e, current_[e], weight);
  double z[max_markov_states];
  for (int i = 0; i < k_; ++i) {
    const LogLaw l = log_law(e, i);
    z[i] = (log_ratio - l.location) / (l.spread * widening_);
  }
  const double u = detail::laplace_mixture_cdf(weight, z, k_);
  const bool outside = u < 0.1 || u > 0.9;
  const double next =
      std::clamp(log_widening_ + o_.calibration_rate * (outside ? 0.8 : -0.2), -1.0, 2.0);
  const bool clamped = next == -1.0 || next == 2.0;
  widening_ = clamped ? std::exp(next) : widening_ * (outside ? widen_up_ : widen_down_);
  log_widening_ = next;
}

inline EdgeForecast MarkovEdgeStates::forecast(NodeId v, int h) const {
  const EdgeLaw l = edge_law(v, h);
  const double median = l.quantile(0.5);
  return {o_.point_window > 0 ? l.densest(o_.point_window, median) : median, median,
          l.quantile(0.1), l.quantile(0.9)};
}

inline EdgePrediction MarkovEdgeStates::predict_path(std::span<const NodeId> edges,
                                                     std::span<const double> delays,
                                                     double start_offset, std::span<double> draws,
                                                     std::uint64_t seed) const {
  if (!delays.empty() && delays.size() != edges.size()) {
    throw InvalidArgument("MarkovEdgeStates::predict_path: " + std::to_string(edges.size()) +
                          " edges but " + std::to_string(delays.size()) + " delays");
  }
  if (!std::isfinite(start_offset) || start_offset < 0) {
    throw InvalidArgument("MarkovEdgeStates::predict_path: start offset " +
                          std::to_string(start_offset) + " must be finite and >= 0");
  }
  for (std::size_t i = 0; i < delays.size(); ++i) {
    if (!std::isfinite(delays[i]) || delays[i] < 0) {
      throw InvalidArgument("MarkovEdgeStates::predict_path: delay " + std::to_string(i) + " is " +
                            std::to_string(delays[i]) + "; delays must be finite and >= 0");
    }
  }
  std::fill(draws.begin(), draws.end(), 0.0);
  EdgePrediction total;
  double elapsed = start_offset;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    checked(edges[i], "predict_path");
    const double delay = delays.empty() ? 0.0 : delays[i];
    elapsed += delay;
    constexpr double farthest = 1e6;  // intervals: a horizon that fits an int, P^h long mixed
    const int h = 1 + static_cast<int>(std::min(elapsed / o_.interval, farthest));
    const EdgeOutlook edge = outlook(edges[i], h);
    total.mean += delay + edge.moments.mean;
    total.variance += edge.moments.variance;
    elapsed += edge.moments.mean;
    if (draws.empty()) continue;
    const std::uint64_t key =
        dynroute::detail::splitmix64(seed ^ dynroute::detail::splitmix64(edges[i].value()));
    edge.law.add_samples(key, delay, draws);
  }
  return total;
}

}  // namespace dynroute::traffic
