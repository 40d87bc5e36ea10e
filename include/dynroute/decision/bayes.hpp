// BayesianScorer: the posterior over candidate routes, P(P_i | real-time info) proportional to
// P(real-time info | P_i) P(P_i), with every term kept for explanations.
//
// Contract
//   Likelihood: the probability that P_i is the fastest under the predicted travel times.
//   - Sampled, when every candidate carries the same number S > 0 of time_samples (drawn with
//     common random numbers, see make_candidate): P_i = (wins_i + 1/2) / (S + n/2), where draw s
//     is won by the candidate fastest in it (ties shared). The draws keep the predictor's heavy
//     tails and the correlation of shared edges, which a normal law of each route loses.
//   - Otherwise independent normals N(mu_i, sigma_i^2 + noise^2) (expected_time, variance; noise
//     a floor so that zero variances do not make the choice a hard step):
//       P_i = integral of phi_i(x) prod_{j != i} (1 - Phi_j(x)) dx,
//     by adaptive Simpson on 32 panels over mu_i +- 8 sigma_i (tolerance 1e-7), normalised to
//     sum to 1.
//   Either way candidates whose times differ by less than their spread share the probability.
//   Prior: uniform without a history. With a RouteHistory (owned by the caller, fed with the
//   realised travel times of past choices), softmax of -estimate_i / temperature, where
//   estimate_i = (trips_i * mean realised time_i + pseudo_trips * static_cost_i) /
//   (trips_i + pseudo_trips): the map's free-flow cost until the route has been driven.
//   Posterior: prior x likelihood, normalised in log space (log-sum-exp); sums to 1.
//   The scores come back by candidate (CandidateScore), optionally over a pool of them (the
//   admissible ones); the candidates are read where they are, never copied.
//   Checked (InvalidArgument): temperature > 0, noise > 0, finite expected times and static costs,
//   non-negative variances; RouteHistory: pseudo_trips > 0, non-empty routes, finite times > 0.
//   Complexity: O(n S) sampled, O(n^2) per quadrature point otherwise (a few hundred points,
//   more where spreads differ by orders of magnitude), for n candidates; a history lookup per
//   candidate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/decision/context.hpp"

namespace dynroute::decision {

struct BayesOptions {
  double temperature = 60.0;  // s, of the history prior
  double noise = 1.0;         // s, added in quadrature to every candidate's spread
};

// Realised travel times of routes driven before, by route (turn-graph nodes). The caller owns it,
// feeds it as vehicles arrive, and hands it to BayesianScorer / BayesianPolicy.
class RouteHistory {
 public:
  explicit RouteHistory(double pseudo_trips = 2.0) : pseudo_trips_(pseudo_trips) {
    if (!(pseudo_trips_ > 0) || !std::isfinite(pseudo_trips_)) {
      throw InvalidArgument("RouteHistory: pseudo_trips " + std::to_string(pseudo_trips) +
                            " must be finite and > 0");
    }
  }
  void record(std::span<const NodeId> route, double realised_seconds);
  std::size_t trips(std::span<const NodeId> route) const;
  // The prior's time estimate: the realised mean, shrunk toward `fallback` (the static cost).
  double estimate(std::span<const NodeId> route, double fallback) const;
  std::size_t routes() const noexcept { return by_route_.size(); }

 private:
  struct Record {
    double trips = 0;
    double total_seconds = 0;
  };
  struct RouteHash {
    std::size_t operator()(const std::vector<std::uint32_t>& route) const noexcept {
      std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the node ids
      for (std::uint32_t v : route) h = (h ^ v) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  static std::vector<std::uint32_t> key(std::span<const NodeId> route) {
    std::vector<std::uint32_t> k(route.size());
    for (std::size_t i = 0; i < route.size(); ++i) k[i] = route[i].value();
    return k;
  }
  const Record* find(std::span<const NodeId> route) const {
    const auto it = by_route_.find(key(route));
    return it == by_route_.end() ? nullptr : &it->second;
  }

  double pseudo_trips_;
  std::unordered_map<std::vector<std::uint32_t>, Record, RouteHash> by_route_;
};

// P(candidate i is the fastest) for independent normal travel times (see the contract). Checked:
// as many deviations as means, finite means, finite deviations > 0.
std::vector<double> probability_fastest(std::span<const double> mean,
                                        std::span<const double> deviation);
// P(candidate i is the fastest) from draws[i][s], the same S draws per candidate (checked).
std::vector<double> probability_fastest(const std::vector<std::span<const double>>& draws);

// The posteriors of scores, by candidate.
std::vector<double> posteriors(std::span<const CandidateScore> scores);

class BayesianScorer {
 public:
  explicit BayesianScorer(BayesOptions options = {}) : o_(options) {
    if (!(o_.temperature > 0)) throw InvalidArgument("BayesianScorer: temperature must be > 0");
    if (!(o_.noise > 0)) throw InvalidArgument("BayesianScorer: noise must be > 0");
  }

  // The scores of every candidate, by candidate (the posterior sums to 1 over them).
  std::vector<CandidateScore> score(std::span<const Candidate> candidates,
                                    const RouteHistory* history = nullptr) const;
  // The scores of the candidates listed in `pool` (indices into candidates), normalised over
  // them; by candidate, all zero outside the pool. Checked: indices in range.
  std::vector<CandidateScore> score(std::span<const Candidate> candidates,
                                    std::span<const std::size_t> pool,
                                    const RouteHistory* history = nullptr) const;
  const BayesOptions& options() const noexcept { return o_; }

 private:
  using Pool = std::vector<const Candidate*>;
  static void check(const Pool& pool);
  std::vector<double> log_prior(const Pool& pool, const RouteHistory* history) const;
  std::vector<double> likelihood(const Pool& pool) const;

  BayesOptions o_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline void RouteHistory::record(std::span<const NodeId> route, double realised_seconds) {
  if (route.empty()) throw InvalidArgument("RouteHistory::record: the route has no edges");
  if (!(realised_seconds > 0) || !std::isfinite(realised_seconds)) {
    throw InvalidArgument("RouteHistory::record: realised time " +
                          std::to_string(realised_seconds) + " s must be finite and > 0");
  }
  Record& r = by_route_[key(route)];
  r.trips += 1;
  r.total_seconds += realised_seconds;
}

inline std::size_t RouteHistory::trips(std::span<const NodeId> route) const {
  const Record* r = find(route);
  return r == nullptr ? 0 : static_cast<std::size_t>(r->trips);
}

inline double RouteHistory::estimate(std::span<const NodeId> route, double fallback) const {
  const Record* r = find(route);
  if (r == nullptr) return fallback;
  return (r->total_seconds + pseudo_trips_ * fallback) / (r->trips + pseudo_trips_);
}

namespace detail {

// Adaptive Simpson's rule on [a, b] to an absolute tolerance; fa, fm, fb are f at a, (a+b)/2, b.
template <class F>
double adaptive_simpson(const F& f, double a, double b, double fa, double fm, double fb,
                        double whole, double tolerance, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
  if (depth <= 0 || std::abs(left + right - whole) <= 15 * tolerance) {
    return left + right + (left + right - whole) / 15;
  }
  return adaptive_simpson(f, a, m, fa, flm, fm, left, tolerance / 2, depth - 1) +
         adaptive_simpson(f, m, b, fm, frm, fb, right, tolerance / 2, depth - 1);
}

}  // namespace detail

inline std::vector<double> probability_fastest(std::span<const double> mean,
                                               std::span<const double> deviation) {
  const std::size_t n = mean.size();
  if (deviation.size() != n) {
    throw InvalidArgument("probability_fastest: " + std::to_string(n) + " means but " +
                          std::to_string(deviation.size()) + " deviations");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(mean[i]) || !(deviation[i] > 0) || !std::isfinite(deviation[i])) {
      throw InvalidArgument("probability_fastest: candidate " + std::to_string(i) + " has mean " +
                            std::to_string(mean[i]) + " and deviation " +
                            std::to_string(deviation[i]) + "; need finite values, deviation > 0");
    }
  }
  std::vector<double> p(n, n == 0 ? 0.0 : 1.0);
  if (n <= 1) return p;
  constexpr double reach = 8.0, tolerance = 1e-7;
  constexpr int max_depth = 40;
  const double density = 1.0 / std::sqrt(2 * std::numbers::pi);
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // z: candidate i's time in its own standard units; the others must all be slower.
    const auto f = [&](double z) {
      const double x = mean[i] + deviation[i] * z;
      double others_slower = density * std::exp(-0.5 * z * z);
      for (std::size_t j = 0; j < n && others_slower > 0; ++j) {
        if (j != i)
          others_slower *= 0.5 * std::erfc((x - mean[j]) / (deviation[j] * std::sqrt(2.0)));
      }
      return others_slower;
    };
    // Panels first, so that no step of another candidate's CDF slips between the first samples.
    constexpr int panels = 32;
    constexpr double width = 2 * reach / panels;
    p[i] = 0;
    double fa = f(-reach);
    for (int k = 0; k < panels; ++k) {
      const double a = -reach + k * width, b = a + width;
      const double fm = f(0.5 * (a + b)), fb = f(b);
      const double whole = width / 6 * (fa + 4 * fm + fb);
      p[i] += detail::adaptive_simpson(f, a, b, fa, fm, fb, whole, tolerance / panels, max_depth);
      fa = fb;
    }
    total += p[i];
  }
  for (double& x : p) x /= total;
  return p;
}

inline std::vector<double> probability_fastest(const std::vector<std::span<const double>>& draws) {
  const std::size_t n = draws.size(), samples = n == 0 ? 0 : draws[0].size();
  for (std::size_t i = 0; i < n; ++i) {
    if (draws[i].size() != samples) {
      throw InvalidArgument("probability_fastest: candidate " + std::to_string(i) + " has " +
                            std::to_string(draws[i].size()) + " draws, candidate 0 has " +
                            std::to_string(samples));
    }
  }
  std::vector<double> wins(n, 0.5);  // the half win keeps every candidate possible
  for (std::size_t s = 0; s < samples; ++s) {
    double best = INFINITY;
    std::size_t ties = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (draws[i][s] < best) {
        best = draws[i][s];
        ties = 1;
      } else if (draws[i][s] == best) {
        ++ties;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (draws[i][s] == best) wins[i] += 1.0 / static_cast<double>(ties);
    }
  }
  const double total = static_cast<double>(samples) + 0.5 * static_cast<double>(n);
  for (double& w : wins) w /= total;
  return wins;
}

inline std::vector<double> posteriors(std::span<const CandidateScore> scores) {
  std::vector<double> out;
  out.reserve(scores.size());
  for (const CandidateScore& s : scores) out.push_back(s.posterior);
  return out;
}

inline void BayesianScorer::check(const Pool& pool) {
  for (std::size_t i = 0; i < pool.size(); ++i) {
    const Candidate& c = *pool[i];
    if (!std::isfinite(c.expected_time) || !std::isfinite(c.static_cost) || !(c.variance >= 0) ||
        !std::isfinite(c.variance)) {
      throw InvalidArgument("BayesianScorer: candidate " + std::to_string(i) +
                            " has expected time " + std::to_string(c.expected_time) +
                            ", static cost " + std::to_string(c.static_cost) + " and variance " +
                            std::to_string(c.variance) +
                            "; need finite values and a variance >= 0");
    }
    for (double t : c.time_samples) {
      if (!(t >= 0) || !std::isfinite(t)) {
        throw InvalidArgument("BayesianScorer: candidate " + std::to_string(i) +
                              " has a time sample " + std::to_string(t) +
                              "; need finite times >= 0");
      }
    }
  }
}

inline std::vector<double> BayesianScorer::log_prior(const Pool& pool,
                                                     const RouteHistory* history) const {
  const double n = static_cast<double>(pool.size());
  if (history == nullptr) return std::vector<double>(pool.size(), -std::log(n));
  std::vector<double> estimate;
  for (const Candidate* c : pool) estimate.push_back(history->estimate(c->nodes, c->static_cost));
  const double best = *std::min_element(estimate.begin(), estimate.end());
  double z = 0;
  for (double e : estimate) z += std::exp(-(e - best) / o_.temperature);
  std::vector<double> out;
  for (double e : estimate) out.push_back(-(e - best) / o_.temperature - std::log(z));
  return out;
}

inline std::vector<double> BayesianScorer::likelihood(const Pool& pool) const {
  const std::size_t samples = pool.front()->time_samples.size();
  const bool sampled = samples > 0 && std::all_of(pool.begin(), pool.end(), [&](const auto* c) {
                         return c->time_samples.size() == samples;
                       });
  std::vector<double> p;
  if (sampled) {
    std::vector<std::span<const double>> draws;
    for (const Candidate* c : pool) draws.emplace_back(c->time_samples);
    p = probability_fastest(draws);
  } else {
    std::vector<double> mean, deviation;
    for (const Candidate* c : pool) {
      mean.push_back(c->expected_time);
      deviation.push_back(std::sqrt(c->variance + o_.noise * o_.noise));
    }
    p = probability_fastest(mean, deviation);
  }
  constexpr double smallest = 1e-300;
  for (double& x : p) x = std::log(std::max(x, smallest));
  return p;
}

inline std::vector<CandidateScore> BayesianScorer::score(std::span<const Candidate> cands,
                                                         const RouteHistory* history) const {
  std::vector<std::size_t> all(cands.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return score(cands, all, history);
}

inline std::vector<CandidateScore> BayesianScorer::score(std::span<const Candidate> cands,
                                                         std::span<const std::size_t> pool_index,
                                                         const RouteHistory* history) const {
  std::vector<CandidateScore> out(cands.size());
  if (pool_index.empty()) return out;
  Pool pool;
  for (std::size_t i : pool_index) {
    if (i >= cands.size()) {
      throw InvalidArgument("BayesianScorer: pool index " + std::to_string(i) + " of " +
                            std::to_string(cands.size()) + " candidates");
    }
    pool.push_back(&cands[i]);
  }
  check(pool);
  const std::vector<double> prior = log_prior(pool, history), like = likelihood(pool);
  double top = -INFINITY;
  for (std::size_t k = 0; k < pool.size(); ++k) top = std::max(top, prior[k] + like[k]);
  double sum = 0;
  for (std::size_t k = 0; k < pool.size(); ++k) sum += std::exp(prior[k] + like[k] - top);
  for (std::size_t k = 0; k < pool.size(); ++k) {
    out[pool_index[k]] = {prior[k], like[k], std::exp(prior[k] + like[k] - top) / sum};
  }
  return out;
}

}  // namespace dynroute::decision
