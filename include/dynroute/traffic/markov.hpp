// MarkovEdgeStates: a Markov chain over the congestion state of every edge, learnt online.
//
// Contract
//   K states per edge (default 4; state 0 is free flow, K-1 the worst). Each observation interval,
//   an edge's congestion score f = w_speed * (1 - v/v_max) + w_density * (density / jam_density)
//   + w_signal * (signal wait / (signal wait + free time)), clamped to [0, 1], is cut into states
//   by K-1 increasing thresholds (default: speed only, thresholds 0.25, 0.5, 0.75).
//   Transitions are counted per edge and per edge class (a class id per edge: by default edges
//   with the same speed limit share a class). Class matrices have a symmetric Dirichlet prior
//   alpha; an edge's matrix shrinks toward its class's with strength beta (pseudo-counts):
//     P_class[i][j] = (N_class[i][j] + alpha) / (N_class[i] + K alpha)
//     P_edge[i][j]  = (n_edge[i][j] + beta P_class[i][j]) / (n_edge[i] + beta)
//   so an edge seen a few times still has a sensible matrix. Per edge and state it keeps the mean
//   and variance of the observed travel time (Welford); a state never seen on the edge uses the
//   free-flow time times the class's mean ratio for that state (default ratios 1, 1.5, 2.5, 4).
//   predict(v, h) gives pi P^h from the current state; expected_time / variance mix the state
//   moments with it. predict_path() is arrival-time aware: each edge is predicted h steps ahead,
//   where h is the expected elapsed time on reaching it divided by the interval length.
//   Checked (InvalidArgument): K >= 2, thresholds increasing in (0, 1), alpha > 0, beta >= 0,
//   interval > 0, ids, observation values finite.
//   Complexity: update O(1) per edge; predict O(K^3 log h); K x K matrices on the stack (K <= 8).
//   Reference: the Markov state model of DynamicRouteGPT (its "Real-Time Information
//   Acquisition"), with the Dirichlet prior and shrinkage added so estimates exist for sparse
//   edges.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"

namespace dynroute::traffic {

// K x K matrices and K-vectors with K <= 8 live on the stack (no allocation per prediction).
inline constexpr int max_markov_states = 8;
using StateMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_markov_states, max_markov_states>;
using StateVector = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, max_markov_states>;

struct MarkovOptions {
  int states = 4;
  std::vector<double> thresholds = {0.25, 0.5, 0.75};  // on the congestion score, K - 1 of them
  double w_speed = 1.0, w_density = 0.0, w_signal = 0.0;
  double jam_density = 0.133;  // vehicles per m per lane (about 7.5 m per vehicle)
  double alpha = 1.0;          // Dirichlet prior on class matrices
  double beta = 5.0;           // shrinkage of edge matrices toward their class
  double interval = 1.0;       // seconds between updates
};

// One edge's state of one interval, as a simulator reports it.
struct EdgeState {
  double mean_speed = 0;    // m/s
  double speed_limit = 1;   // m/s (v_max)
  double density = 0;       // vehicles per m per lane
  double signal_ratio = 0;  // signal wait / (signal wait + free time), in [0, 1]
  double travel_time = -1;  // s; negative: not measured this interval
};

struct EdgePrediction {
  double mean = 0;      // expected travel time, s
  double variance = 0;  // s^2
};

class MarkovEdgeStates {
 public:
  // edges: how many edges (turn-graph nodes); free_time[v]: free-flow time of edge v;
  // edge_class[v]: class id in [0, classes).
  MarkovEdgeStates(std::vector<double> free_time, std::vector<std::uint32_t> edge_class,
                   MarkovOptions options = {});
  // Convenience: classes by equal free-flow speed are the caller's choice; this one puts every
  // edge in class 0.
  explicit MarkovEdgeStates(std::vector<double> free_time, MarkovOptions options = {})
      : MarkovEdgeStates(free_time, std::vector<std::uint32_t>(free_time.size(), 0), options) {}

  int classify(const EdgeState& s) const noexcept;
  // One interval's observation of edge v: counts the transition from its last state.
  void observe(NodeId v, const EdgeState& s);
  // Sets the current state without counting a transition (e.g. at start-up).
  void set_state(NodeId v, int state);

  int state(NodeId v) const noexcept { return current_[v.index()]; }
  StateMatrix transition_matrix(NodeId v) const;
  StateMatrix class_matrix(std::uint32_t c) const;
  // pi P^h, starting from the edge's current state (or `from` if given).
  StateVector predict(NodeId v, int h, int from = -1) const;
  EdgePrediction expected_time(NodeId v, int h) const;
  // Mean and variance of a state's travel time on the edge (with the class fallback).
  EdgePrediction state_time(NodeId v, int state) const;

  // Arrival-time aware prediction along edges v0, v1, ... (the vehicle enters v0 after
  // `start_offset` seconds); edges are assumed independent for the variance.
  EdgePrediction predict_path(const std::vector<NodeId>& edges, double start_offset = 0) const;

  std::size_t num_edges() const noexcept { return free_time_.size(); }
  int num_states() const noexcept { return k_; }
  double interval() const noexcept { return o_.interval; }
  std::uint64_t transitions(NodeId v) const noexcept { return edge_total_[v.index()]; }

 private:
  std::size_t cell(std::size_t v, int i, int j) const noexcept {
    return (v * static_cast<std::size_t>(k_) + static_cast<std::size_t>(i)) *
               static_cast<std::size_t>(k_) +
           static_cast<std::size_t>(j);
  }
  void check_node(NodeId v, const char* where) const;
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
  std::vector<int> current_;
  // Welford moments of travel time per (edge, state), and of the ratio to free flow per (class,
  // state).
  std::vector<double> n_, mean_, m2_;
  std::vector<double> class_n_, class_ratio_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline MarkovEdgeStates::MarkovEdgeStates(std::vector<double> free_time,
                                          std::vector<std::uint32_t> edge_class,
                                          MarkovOptions options)
    : o_(std::move(options)),
      k_(o_.states),
      free_time_(std::move(free_time)),
      class_of_(std::move(edge_class)) {
  if (k_ < 2 || k_ > max_markov_states) {
    throw InvalidArgument("MarkovEdgeStates: states " + std::to_string(k_) + " is outside [2, " +
                          std::to_string(max_markov_states) + "]");
  }
  if (o_.thresholds.size() != static_cast<std::size_t>(k_ - 1)) {
    throw InvalidArgument("MarkovEdgeStates: " + std::to_string(k_) + " states need " +
                          std::to_string(k_ - 1) + " thresholds, got " +
                          std::to_string(o_.thresholds.size()));
  }
  for (std::size_t i = 0; i < o_.thresholds.size(); ++i) {
    const double t = o_.thresholds[i];
    if (!(t > 0 && t < 1) || (i > 0 && !(t > o_.thresholds[i - 1]))) {
      throw InvalidArgument("MarkovEdgeStates: threshold " + std::to_string(t) +
                            " must lie in (0, 1) and increase");
    }
  }
  if (!(o_.alpha > 0)) throw InvalidArgument("MarkovEdgeStates: alpha must be > 0");
  if (!(o_.beta >= 0)) throw InvalidArgument("MarkovEdgeStates: beta must be >= 0");
  if (!(o_.interval > 0)) throw InvalidArgument("MarkovEdgeStates: interval must be > 0");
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
  current_.assign(n, 0);
  n_.assign(n * static_cast<std::size_t>(k_), 0.0);
  mean_.assign(n_.size(), 0.0);
  m2_.assign(n_.size(), 0.0);
  class_n_.assign(classes_ * static_cast<std::size_t>(k_), 0.0);
  class_ratio_.assign(class_n_.size(), 0.0);
}

inline void MarkovEdgeStates::check_node(NodeId v, const char* where) const {
  if (!v.valid() || v.index() >= free_time_.size()) {
    throw InvalidArgument(std::string("MarkovEdgeStates::") + where + ": edge " +
                          (v.valid() ? std::to_string(v.value()) : std::string("<invalid>")) +
                          " is out of range: " + std::to_string(free_time_.size()) + " edges");
  }
}

inline int MarkovEdgeStates::classify(const EdgeState& s) const noexcept {
  const double ratio = s.speed_limit > 0 ? std::clamp(s.mean_speed / s.speed_limit, 0.0, 1.0) : 1.0;
  double f = o_.w_speed * (1.0 - ratio) +
             o_.w_density * std::clamp(s.density / o_.jam_density, 0.0, 1.0) +
             o_.w_signal * std::clamp(s.signal_ratio, 0.0, 1.0);
  f = std::clamp(f, 0.0, 1.0);
  int state = 0;
  while (state < k_ - 1 && f >= o_.thresholds[static_cast<std::size_t>(state)]) ++state;
  return state;
}

inline void MarkovEdgeStates::set_state(NodeId v, int state) {
  check_node(v, "set_state");
  if (state < 0 || state >= k_) {
    throw InvalidArgument("MarkovEdgeStates::set_state: state " + std::to_string(state) +
                          " is outside [0, " + std::to_string(k_) + ")");
  }
  current_[v.index()] = state;
}

inline void MarkovEdgeStates::observe(NodeId v, const EdgeState& s) {
  check_node(v, "observe");
  if (!std::isfinite(s.mean_speed) || !std::isfinite(s.speed_limit) || !std::isfinite(s.density) ||
      !std::isfinite(s.signal_ratio) || !std::isfinite(s.travel_time)) {
    throw InvalidArgument("MarkovEdgeStates::observe: edge " + std::to_string(v.value()) +
                          " got a non-finite value");
  }
  const std::size_t e = v.index();
  const int next = classify(s);
  const int prev = current_[e];
  const std::uint32_t c = class_of_[e];
  edge_counts_[cell(e, prev, next)] += 1;
  class_counts_[cell(c, prev, next)] += 1;
  ++edge_total_[e];
  current_[e] = next;
  if (s.travel_time > 0) {
    const std::size_t slot = e * static_cast<std::size_t>(k_) + static_cast<std::size_t>(next);
    n_[slot] += 1;
    const double d = s.travel_time - mean_[slot];
    mean_[slot] += d / n_[slot];
    m2_[slot] += d * (s.travel_time - mean_[slot]);
    const std::size_t cs = c * static_cast<std::size_t>(k_) + static_cast<std::size_t>(next);
    class_n_[cs] += 1;
    class_ratio_[cs] += (s.travel_time / free_time_[e] - class_ratio_[cs]) / class_n_[cs];
  }
}

inline StateMatrix MarkovEdgeStates::class_matrix(std::uint32_t c) const {
  if (c >= classes_) {
    throw InvalidArgument("MarkovEdgeStates::class_matrix: class " + std::to_string(c) +
                          " is out of range: " + std::to_string(classes_) + " classes");
  }
  StateMatrix p(k_, k_);
  for (int i = 0; i < k_; ++i) {
    double row = 0;
    for (int j = 0; j < k_; ++j) row += class_counts_[cell(c, i, j)];
    for (int j = 0; j < k_; ++j)
      p(i, j) = (class_counts_[cell(c, i, j)] + o_.alpha) / (row + k_ * o_.alpha);
  }
  return p;
}

inline StateMatrix MarkovEdgeStates::transition_matrix(NodeId v) const {
  check_node(v, "transition_matrix");
  const StateMatrix prior = class_matrix(class_of_[v.index()]);
  StateMatrix p(k_, k_);
  for (int i = 0; i < k_; ++i) {
    double row = 0;
    for (int j = 0; j < k_; ++j) row += edge_counts_[cell(v.index(), i, j)];
    for (int j = 0; j < k_; ++j) {
      p(i, j) = (edge_counts_[cell(v.index(), i, j)] + o_.beta * prior(i, j)) / (row + o_.beta);
    }
    if (row + o_.beta == 0) p.row(i) = prior.row(i);
  }
  return p;
}

inline StateVector MarkovEdgeStates::predict(NodeId v, int h, int from) const {
  check_node(v, "predict");
  if (h < 0) throw InvalidArgument("MarkovEdgeStates::predict: h " + std::to_string(h) + " < 0");
  StateVector pi = StateVector::Zero(k_);
  pi(from >= 0 && from < k_ ? from : current_[v.index()]) = 1.0;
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

inline EdgePrediction MarkovEdgeStates::state_time(NodeId v, int state) const {
  const std::size_t slot =
      v.index() * static_cast<std::size_t>(k_) + static_cast<std::size_t>(state);
  if (n_[slot] >= 1) return {mean_[slot], n_[slot] >= 2 ? m2_[slot] / (n_[slot] - 1) : 0.0};
  const std::size_t cs =
      class_of_[v.index()] * static_cast<std::size_t>(k_) + static_cast<std::size_t>(state);
  static constexpr double default_ratio[] = {1.0, 1.5, 2.5, 4.0};
  const double ratio =
      class_n_[cs] >= 1 ? class_ratio_[cs] : (state < 4 ? default_ratio[state] : 1.0 + state);
  return {free_time_[v.index()] * ratio, 0.0};
}

inline EdgePrediction MarkovEdgeStates::expected_time(NodeId v, int h) const {
  const StateVector pi = predict(v, h);
  double mean = 0, second = 0;
  for (int i = 0; i < k_; ++i) {
    const EdgePrediction s = state_time(v, i);
    mean += pi(i) * s.mean;
    second += pi(i) * (s.variance + s.mean * s.mean);
  }
  return {mean, std::max(0.0, second - mean * mean)};
}

inline EdgePrediction MarkovEdgeStates::predict_path(const std::vector<NodeId>& edges,
                                                     double start_offset) const {
  EdgePrediction total;
  double elapsed = start_offset;
  for (NodeId v : edges) {
    const int h = static_cast<int>(std::lround(elapsed / o_.interval));
    const EdgePrediction e = expected_time(v, h);
    total.mean += e.mean;
    total.variance += e.variance;
    elapsed += e.mean;
  }
  return total;
}

}  // namespace dynroute::traffic
