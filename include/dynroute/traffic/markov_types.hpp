// The options and results of MarkovEdgeStates (traffic/markov.hpp): what a caller sets and reads
// without the estimator itself.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/traffic/edge_law.hpp"

namespace dynroute::traffic {

// K x K matrices and K-vectors with K <= 8 (max_markov_states) live on the stack (no allocation
// per prediction).
using StateMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_markov_states, max_markov_states>;
using StateVector = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, max_markov_states>;

struct MarkovOptions {
  // On r = ln(travel time / free-flow time); K - 1 of them.
  std::vector<double> thresholds = {0.2, 0.7, 1.6};
  double alpha = 0.5;              // Dirichlet prior on class matrices
  double beta = 3.0;               // shrinkage of edge matrices toward their class
  double interval = 30.0;          // seconds between observations
  double min_edge_samples = 3.0;   // below this, a state's law is the class's
  double calibration_rate = 0.01;  // step of the spread's self-calibration (0: off)
  double point_window = 0.15;      // half-width on r of forecast().point's window (0: median)
};

struct EdgePrediction {
  double mean = 0;      // expected travel time, s
  double variance = 0;  // s^2
};

// One edge's prediction h intervals ahead: what sums along a route, and the law draws come from.
struct EdgeOutlook {
  EdgePrediction moments;
  EdgeLaw law;
};

// The predictive distribution of one edge's travel time, summarised.
struct EdgeForecast {
  double point = 0;   // s, the centre of the densest window (MarkovOptions::point_window)
  double median = 0;  // s
  double lower = 0;   // s, 10 % quantile
  double upper = 0;   // s, 90 % quantile
};

// Throws InvalidArgument naming the first option out of its range (markov.hpp's contract).
inline void check(const MarkovOptions& o) {
  const int k = static_cast<int>(o.thresholds.size()) + 1;
  if (k < 2 || k > max_markov_states) {
    throw InvalidArgument("MarkovEdgeStates: " + std::to_string(o.thresholds.size()) +
                          " thresholds give " + std::to_string(k) + " states, outside [2, " +
                          std::to_string(max_markov_states) + "]");
  }
  for (std::size_t i = 0; i < o.thresholds.size(); ++i) {
    const double t = o.thresholds[i];
    if (!std::isfinite(t) || (i > 0 && !(t > o.thresholds[i - 1]))) {
      throw InvalidArgument("MarkovEdgeStates: threshold " + std::to_string(i) + " is " +
                            std::to_string(t) + "; thresholds must be finite and increase");
    }
  }
  if (!(o.alpha > 0) || !std::isfinite(o.alpha)) {
    throw InvalidArgument("MarkovEdgeStates: alpha must be finite and > 0");
  }
  if (!(o.beta >= 0) || !std::isfinite(o.beta)) {
    throw InvalidArgument("MarkovEdgeStates: beta must be finite and >= 0");
  }
  if (!(o.interval > 0) || !std::isfinite(o.interval)) {
    throw InvalidArgument("MarkovEdgeStates: interval " + std::to_string(o.interval) +
                          " must be finite and > 0");
  }
  if (!(o.min_edge_samples >= 1)) {
    throw InvalidArgument("MarkovEdgeStates: min_edge_samples must be >= 1");
  }
  if (!(o.point_window >= 0) || !std::isfinite(o.point_window)) {
    throw InvalidArgument("MarkovEdgeStates: point_window " + std::to_string(o.point_window) +
                          " must be finite and >= 0");
  }
  if (!(o.calibration_rate >= 0) || !std::isfinite(o.calibration_rate)) {
    throw InvalidArgument("MarkovEdgeStates: calibration_rate " +
                          std::to_string(o.calibration_rate) + " must be finite and >= 0");
  }
}

}  // namespace dynroute::traffic
