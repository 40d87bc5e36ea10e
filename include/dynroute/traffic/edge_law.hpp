// EdgeLaw: the predictive law of one edge's travel time, a mixture over congestion states of
// Laplace laws on r = ln(time / free-flow time), as MarkovEdgeStates (traffic/markov.hpp)
// predicts it. A value type: no reference to the estimator.
//
// Contract
//   cdf_log_ratio(r): the mixture's CDF at r. quantile(p): the time (s) at which the CDF reaches
//   p, by 48 bisection steps over the components' +- 20 spreads. densest(half_width, median): see
//   below. sample(bits): a draw from 64 random bits, exact up to the 4096-level quantile table.
//   Not checked: a law built by hand needs states in [1, max_markov_states], weights summing to 1
//   and spreads > 0.
//   Complexity: O(states) per CDF and per draw, O(48 states) per quantile.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace dynroute::traffic {

inline constexpr int max_markov_states = 8;

// The predictive law of one edge's travel time h intervals ahead: a mixture over the K states of
// Laplace laws on r = ln(time / free-flow time). A value type: no reference to the estimator.
// MarkovEdgeStates::edge_law fills it; one built by hand needs states >= 1, weights summing to 1
// and spreads > 0.
struct EdgeLaw {
  int states = 0;
  double free_time = 1;  // s
  double weight[max_markov_states] = {};
  double location[max_markov_states] = {};  // of r
  double spread[max_markov_states] = {};    // of r (the Laplace scale)

  double cdf_log_ratio(double log_ratio) const;
  double quantile(double p) const;  // s
  // The centre (s) of the window [r - half_width, r + half_width] holding the most probability,
  // among r = ln(median / free_time) and the states' locations; `median` is quantile(0.5).
  double densest(double half_width, double median) const;
  // A draw from 64 random bits, s: the high 32 pick the state, the low 12 the quantile of its
  // Laplace law (a 4096-level table: the law is cut at +- 8.3 spreads, 0.03 % of its mass).
  double sample(std::uint64_t bits) const;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline double EdgeLaw::cdf_log_ratio(double log_ratio) const {
  double total = 0;
  for (int i = 0; i < states; ++i) {
    const double z = (log_ratio - location[i]) / spread[i];
    total += weight[i] * (z < 0 ? 0.5 * std::exp(z) : 1.0 - 0.5 * std::exp(-z));
  }
  return total;
}

inline double EdgeLaw::quantile(double p) const {
  double low = INFINITY, high = -INFINITY;
  for (int i = 0; i < states; ++i) {
    if (weight[i] <= 0) continue;
    low = std::min(low, location[i] - 20 * spread[i]);
    high = std::max(high, location[i] + 20 * spread[i]);
  }
  for (int step = 0; step < 48; ++step) {
    const double mid = 0.5 * (low + high);
    (cdf_log_ratio(mid) < p ? low : high) = mid;
  }
  return free_time * std::exp(0.5 * (low + high));
}

namespace detail {

inline constexpr int laplace_levels = 4096;

// Quantiles of the standard Laplace law at (k + 1/2) / 4096, k = 0 ... 4095.
inline const std::array<float, laplace_levels>& standard_laplace_quantiles() {
  static const std::array<float, laplace_levels> table = [] {
    std::array<float, laplace_levels> q{};
    for (int k = 0; k < laplace_levels; ++k) {
      const double centred = (k + 0.5) / laplace_levels - 0.5;
      q[static_cast<std::size_t>(k)] =
          static_cast<float>(-std::copysign(1.0, centred) * std::log1p(-2.0 * std::abs(centred)));
    }
    return q;
  }();
  return table;
}

}  // namespace detail

inline double EdgeLaw::sample(std::uint64_t bits) const {
  constexpr double scale = 1.0 / 4294967296.0;
  const double pick_state = (static_cast<double>(bits >> 32) + 0.5) * scale;
  int i = 0;
  for (double cumulative = weight[0]; i + 1 < states && pick_state >= cumulative;) {
    cumulative += weight[++i];
  }
  const float q = detail::standard_laplace_quantiles()[bits & (detail::laplace_levels - 1)];
  return free_time * std::exp(static_cast<float>(location[i] + spread[i] * q));
}

inline double EdgeLaw::densest(double half_width, double median) const {
  double best_centre = std::log(median / free_time);
  double best_mass =
      cdf_log_ratio(best_centre + half_width) - cdf_log_ratio(best_centre - half_width);
  for (int i = 0; i < states; ++i) {
    if (weight[i] <= 0) continue;
    const double mass =
        cdf_log_ratio(location[i] + half_width) - cdf_log_ratio(location[i] - half_width);
    if (mass > best_mass) {
      best_mass = mass;
      best_centre = location[i];
    }
  }
  return free_time * std::exp(best_centre);
}

}  // namespace dynroute::traffic
