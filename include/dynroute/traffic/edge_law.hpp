// EdgeLaw: the predictive law of one edge's travel time, a mixture over congestion states of
// Laplace laws on r = ln(time / free-flow time), as MarkovEdgeStates (traffic/markov.hpp)
// predicts it. A value type: no reference to the estimator.
//
// Contract
//   cdf_log_ratio(r): the mixture's CDF at r. quantile(p): the time (s) at which the CDF reaches
//   p, by 48 bisection steps over the components' +- 20 spreads. densest(half_width, median): see
//   below. sample(bits): a draw from 64 random bits, exact up to the 4096-level quantile table
//   and an exponential within 2e-7 of std::exp (exponents clamped to [-87, 88], where a float's
//   range ends); add_samples(key, offset, draws) is sample for the bits splitmix64(key + s), s =
//   0, 1, ..., in one pass that vectorises the exponentials.
//   Not checked: a law built by hand needs states in [1, max_markov_states], weights summing to 1
//   and spreads > 0.
//   Complexity: O(states) per CDF and per draw, O(48 states) per quantile.
//   Docs: the draws' accuracy and speed, docs/design-notes.md ("Decision speed").
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dynroute/core/random.hpp"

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
  // draws[s] += offset + sample(splitmix64(key + s)) for every s, in one pass.
  void add_samples(std::uint64_t key, double offset, std::span<double> draws) const;
};

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

// e^x for x in [-87, 88] (the caller clamps: a comparison here would keep the loop that calls it
// from vectorising), within 2e-7 of std::exp relatively, in plain arithmetic: x = n ln 2 + r with
// |r| <= ln 2 / 2 (n rounded by adding 1.5 x 2^23), e^r by its Taylor polynomial of degree 7,
// 2^n put into the exponent bits.
inline float exp_float(float x) {
  constexpr float round = 12582912.0f;
  const float shifted = x * 1.44269504f + round;
  const float nf = shifted - round;
  const std::int32_t n = std::bit_cast<std::int32_t>(shifted) - std::bit_cast<std::int32_t>(round);
  const float r = (x - nf * 0.693145751953125f) - nf * 1.428606765330187e-6f;
  const float r2 = r * r;  // Estrin's scheme: shorter dependency chains than Horner's
  const float low = (1.0f + r) + r2 * (0.5f + r * (1.0f / 6));
  const float high = (1.0f / 24 + r * (1.0f / 120)) + r2 * (1.0f / 720 + r * (1.0f / 5040));
  return (low + (r2 * r2) * high) * std::bit_cast<float>(static_cast<std::uint32_t>(n + 127) << 23);
}

// The standard Laplace law's CDF at z (to within 1e-7: exp_float).
inline double laplace_cdf(double z) {
  const double half_tail = 0.5 * exp_float(static_cast<float>(std::max(-std::abs(z), -87.0)));
  return z < 0 ? half_tail : 1.0 - half_tail;
}

// sum_i weight[i] laplace_cdf(z[i]) over i < states, the same terms in the same order, with the
// exponentials in one fixed-width loop that vectorises (a mixture's CDF is on the path of every
// observation's calibration and of every quantile's bisection step).
inline double laplace_mixture_cdf(const double* weight, const double* z, int states) {
  float argument[max_markov_states];
  for (int i = 0; i < max_markov_states; ++i) {
    argument[i] = i < states ? static_cast<float>(std::max(-std::abs(z[i]), -87.0)) : 0.0f;
  }
  float tail[max_markov_states];
  for (int i = 0; i < max_markov_states; ++i) tail[i] = exp_float(argument[i]);
  double total = 0;
  for (int i = 0; i < states; ++i) {
    const double half_tail = 0.5 * tail[i];
    total += weight[i] * (z[i] < 0 ? half_tail : 1.0 - half_tail);
  }
  return total;
}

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

// A draw's exponent, location + spread x quantile, where exp_float takes it.
inline float sample_exponent(double location, double spread, float quantile) {
  return static_cast<float>(std::clamp(location + spread * quantile, -87.0, 88.0));
}

// The state a draw's high 32 bits pick: the first whose cumulative weight exceeds their quantile.
inline int pick_state(const double* cumulative, int states, std::uint64_t bits) {
  constexpr double scale = 1.0 / 4294967296.0;
  const double u = (static_cast<double>(bits >> 32) + 0.5) * scale;
  int i = 0;
  for (int j = 0; j + 1 < states; ++j) i += u >= cumulative[j] ? 1 : 0;
  return i;
}

}  // namespace detail

inline double EdgeLaw::cdf_log_ratio(double log_ratio) const {
  double z[max_markov_states];
  for (int i = 0; i < states; ++i) z[i] = (log_ratio - location[i]) / spread[i];
  return detail::laplace_mixture_cdf(weight, z, states);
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

inline double EdgeLaw::sample(std::uint64_t bits) const {
  double cumulative[max_markov_states];
  double sum = 0;
  for (int i = 0; i < states; ++i) cumulative[i] = sum += weight[i];
  const int i = detail::pick_state(cumulative, states, bits);
  const float q = detail::standard_laplace_quantiles()[bits & (detail::laplace_levels - 1)];
  return free_time * detail::exp_float(detail::sample_exponent(location[i], spread[i], q));
}

inline void EdgeLaw::add_samples(std::uint64_t key, double offset, std::span<double> draws) const {
  double cumulative[max_markov_states];
  double sum = 0;
  for (int i = 0; i < states; ++i) cumulative[i] = sum += weight[i];
  const auto& quantiles = detail::standard_laplace_quantiles();
  constexpr std::size_t block = 64;
  float argument[block];
  for (std::size_t begin = 0; begin < draws.size(); begin += block) {
    const std::size_t n = std::min(block, draws.size() - begin);
    for (std::size_t s = 0; s < n; ++s) {
      const std::uint64_t bits = dynroute::detail::splitmix64(key + begin + s);
      const int i = detail::pick_state(cumulative, states, bits);
      argument[s] = detail::sample_exponent(location[i], spread[i],
                                            quantiles[bits & (detail::laplace_levels - 1)]);
    }
    for (std::size_t s = 0; s < n; ++s) {
      draws[begin + s] += offset + free_time * detail::exp_float(argument[s]);
    }
  }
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
