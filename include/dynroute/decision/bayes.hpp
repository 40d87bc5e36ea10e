// BayesianScorer: the posterior over candidate routes, P(P_i | real-time info) proportional to
// P(real-time info | P_i) P(P_i), with every term kept for explanations.
//
// Contract
//   Prior: softmax of -static_cost / temperature (free-flow cost: what a driver expects from the
//   map), mixed with historical choice frequencies, (1 - history_weight) * softmax +
//   history_weight * (count_i + 1) / (total + n), where count_i is how often this route (by its
//   edges) was chosen before (record_choice).
//   Likelihood of the real-time information given P_i: the probability that P_i is the fastest
//   under the predicted travel-time distributions, treated as independent normals N(mu, sigma^2)
//   and approximated by the product of pairwise terms:
//     log L_i = sum_{j != i} log Phi((mu_j - mu_i) / sqrt(sigma_i^2 + sigma_j^2 + noise^2))
//   where noise (s) is the spread of any travel-time estimate, so equal predictions tie and zero
//   variances do not make the likelihood a hard step.
//   Posterior: normalised in log space (log-sum-exp); sums to 1.
//   Checked (InvalidArgument): temperature > 0, history_weight in [0, 1], noise > 0, finite
//   expected times and static costs, non-negative variances.
//   Complexity: O(n^2) for n candidates.
#pragma once

#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/context.hpp"

namespace dynroute::decision {

struct BayesOptions {
  double temperature = 60.0;    // s
  double history_weight = 0.0;  // 0: no history
  double noise = 5.0;           // s
};

class BayesianScorer {
 public:
  explicit BayesianScorer(BayesOptions options = {}) : o_(options) {
    if (!(o_.temperature > 0)) throw InvalidArgument("BayesianScorer: temperature must be > 0");
    if (!(o_.history_weight >= 0 && o_.history_weight <= 1)) {
      throw InvalidArgument("BayesianScorer: history_weight " + std::to_string(o_.history_weight) +
                            " is outside [0, 1]");
    }
    if (!(o_.noise > 0)) throw InvalidArgument("BayesianScorer: noise must be > 0");
  }

  // Fills log_prior, log_likelihood and posterior of every candidate.
  void score(std::vector<Candidate>& candidates) const;

  // Remembers a choice, for the history part of the prior.
  void record_choice(const Candidate& c) { history_[key(c)] += 1; }
  const BayesOptions& options() const noexcept { return o_; }

 private:
  static std::string key(const Candidate& c) {
    std::string k;
    for (const auto& e : c.edges) k += e + '\n';
    return k;
  }
  static double log_phi(double z) {
    // log of the standard normal CDF, accurate in the far left tail too.
    if (z > -5) return std::log(0.5 * std::erfc(-z / std::sqrt(2.0)));
    return -0.5 * z * z - std::log(-z) - 0.5 * std::log(2 * std::numbers::pi);
  }

  BayesOptions o_;
  std::map<std::string, double> history_;
};

inline void BayesianScorer::score(std::vector<Candidate>& cands) const {
  const std::size_t n = cands.size();
  if (n == 0) return;
  for (std::size_t i = 0; i < n; ++i) {
    const Candidate& c = cands[i];
    if (!std::isfinite(c.expected_time) || !std::isfinite(c.static_cost) || !(c.variance >= 0)) {
      throw InvalidArgument("BayesianScorer: candidate " + std::to_string(i) +
                            " has expected time " + std::to_string(c.expected_time) +
                            ", static cost " + std::to_string(c.static_cost) + " and variance " +
                            std::to_string(c.variance) + "; need finite values, variance >= 0");
    }
  }
  // Prior.
  double best = cands[0].static_cost;
  for (const auto& c : cands) best = std::min(best, c.static_cost);
  double z = 0, total = 0;
  for (const auto& c : cands) {
    z += std::exp(-(c.static_cost - best) / o_.temperature);
    const auto it = history_.find(key(c));
    total += it == history_.end() ? 0.0 : it->second;
  }
  for (auto& c : cands) {
    const double soft = std::exp(-(c.static_cost - best) / o_.temperature) / z;
    const auto it = history_.find(key(c));
    const double count = it == history_.end() ? 0.0 : it->second;
    const double hist = (count + 1.0) / (total + static_cast<double>(n));
    c.log_prior = std::log((1 - o_.history_weight) * soft + o_.history_weight * hist);
  }
  // Likelihood.
  for (std::size_t i = 0; i < n; ++i) {
    double ll = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double sd = std::sqrt(cands[i].variance + cands[j].variance + o_.noise * o_.noise);
      ll += log_phi((cands[j].expected_time - cands[i].expected_time) / sd);
    }
    cands[i].log_likelihood = ll;
  }
  // Posterior, normalised with log-sum-exp.
  double top = -INFINITY;
  for (const auto& c : cands) top = std::max(top, c.log_prior + c.log_likelihood);
  double sum = 0;
  for (const auto& c : cands) sum += std::exp(c.log_prior + c.log_likelihood - top);
  for (auto& c : cands) c.posterior = std::exp(c.log_prior + c.log_likelihood - top) / sum;
}

}  // namespace dynroute::decision
