// The DecisionPolicy concept and the policies that need no language model: argmin, rule-based,
// Bayesian, and a fallback chain that takes the first policy that succeeds.
//
// Contract
//   A DecisionPolicy is any type with `Decision decide(const DecisionContext&)`. It returns the
//   index of a candidate and a Rationale: rankings per criterion, violations of the driver's
//   preferences, for each rejected candidate how much worse it is and why, and a paragraph of text
//   in the shape of the paper's appendix. A policy that cannot decide (an LLM that times out or
//   answers nonsense) throws PolicyFailure; FallbackChain then asks the next one.
//   Policies:
//     ArgminPolicy     least expected time (ties: fewer traffic lights, then lower index); it
//                      ignores the preferences, which the rationale still reports as violations.
//     RuleBasedPolicy  lexicographic: no forbidden edge if any candidate has none; then the most
//                      mandatory edges covered; then expected time; then traffic lights; then
//                      index.
//     BayesianPolicy   scores the candidates that the rules' first two criteria allow (the
//                      preferences are hard constraints) with a BayesianScorer, its prior from the
//                      caller's RouteHistory if one is given, and takes the largest posterior
//                      (ties: lower expected time, then index); the others get posterior 0.
//   Checked: an empty candidate list throws InvalidArgument.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <numeric>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/bayes.hpp"
#include "dynroute/decision/context.hpp"
#include "dynroute/decision/rationale.hpp"

namespace dynroute::decision {

// A policy could not decide (and says why); FallbackChain moves on to the next policy.
class PolicyFailure : public Error {
 public:
  using Error::Error;
};

template <class P>
concept DecisionPolicy = requires(P& policy, const DecisionContext& context) {
  { policy.decide(context) } -> std::same_as<Decision>;
};

// A policy that prepares a whole batch of decisions at once (a language model's sends the prompts
// concurrently): the navigator calls prefetch(batch) before it calls decide() for each of them.
template <class P>
concept BatchDecisionPolicy = DecisionPolicy<P> &&
    requires(P& policy, std::span<const DecisionContext* const> batch) {
  policy.prefetch(batch);
};

// Candidates with no forbidden edge if there are any, narrowed to those covering the most
// mandatory edges: the set every constraint-respecting policy chooses from.
std::vector<std::size_t> admissible(const DecisionContext& ctx);

struct ArgminPolicy {
  static constexpr const char* name() noexcept { return "argmin"; }
  Decision decide(const DecisionContext& ctx) const;
};

struct RuleBasedPolicy {
  static constexpr const char* name() noexcept { return "rules"; }
  Decision decide(const DecisionContext& ctx) const;
};

// The Bayesian policy's choice before its rationale: what LlmPolicy puts into its prompt.
struct BayesianChoice {
  std::size_t chosen = 0;
  std::vector<CandidateScore> scores;  // by candidate; zero outside the admissible ones
};

class BayesianPolicy {
 public:
  // `history`, if given, is the caller's and must outlive the policy; it shapes the prior.
  explicit BayesianPolicy(BayesOptions options = {}, const RouteHistory* history = nullptr)
      : scorer_(options), history_(history) {}
  static constexpr const char* name() noexcept { return "bayes"; }
  Decision decide(const DecisionContext& ctx) const;
  // The scores and the choice, without the rationale.
  BayesianChoice choose(const DecisionContext& ctx) const;
  const BayesianScorer& scorer() const noexcept { return scorer_; }

 private:
  BayesianScorer scorer_;
  const RouteHistory* history_;
};

// Asks each policy in turn; the first that returns a valid index decides. If all fail, throws
// PolicyFailure listing every failure.
template <DecisionPolicy... Ps>
class FallbackChain {
 public:
  explicit FallbackChain(Ps... policies) : policies_(std::move(policies)...) {}
  Decision decide(const DecisionContext& ctx) {
    std::vector<std::string> failures;
    std::optional<Decision> out;
    std::apply([&](auto&... p) { (try_one(p, ctx, failures, out), ...); }, policies_);
    if (!out) {
      std::string all;
      for (const auto& f : failures) all += (all.empty() ? "" : "; ") + f;
      throw PolicyFailure("every policy of the chain failed: " + all);
    }
    out->rationale.fallbacks = std::move(failures);
    return std::move(*out);
  }

 private:
  template <class P>
  static void try_one(P& p, const DecisionContext& ctx, std::vector<std::string>& failures,
                      std::optional<Decision>& out) {
    if (out) return;
    try {
      Decision d = p.decide(ctx);
      if (d.chosen >= ctx.candidates.size()) {
        failures.push_back(policy_name(p) + ": chose candidate " + std::to_string(d.chosen) +
                           " of " + std::to_string(ctx.candidates.size()));
        return;
      }
      out = std::move(d);
    } catch (const PolicyFailure& e) {
      failures.push_back(policy_name(p) + ": " + e.what());
    }
  }
  template <class P>
  static std::string policy_name(const P& p) {
    if constexpr (requires { p.name(); }) {
      return std::string(p.name());
    } else if constexpr (std::same_as<P, ArgminPolicy>) {
      return "argmin";
    } else if constexpr (std::same_as<P, RuleBasedPolicy>) {
      return "rules";
    } else if constexpr (std::same_as<P, BayesianPolicy>) {
      return "bayes";
    } else {
      return "policy";
    }
  }
  std::tuple<Ps...> policies_;
};

static_assert(DecisionPolicy<ArgminPolicy>);
static_assert(DecisionPolicy<RuleBasedPolicy>);
static_assert(DecisionPolicy<BayesianPolicy>);
static_assert(DecisionPolicy<FallbackChain<BayesianPolicy, RuleBasedPolicy>>);

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

inline void require_candidates(const DecisionContext& ctx) {
  if (ctx.candidates.empty()) {
    throw InvalidArgument("decide: vehicle '" + ctx.vehicle + "' at junction '" +
                          ctx.next_junction.id + "' has no candidate routes");
  }
}

}  // namespace detail

inline std::vector<std::size_t> admissible(const DecisionContext& ctx) {
  std::vector<std::size_t> legal;
  for (std::size_t i = 0; i < ctx.candidates.size(); ++i) {
    if (ctx.candidates[i].forbidden_hit.empty()) legal.push_back(i);
  }
  if (legal.empty()) {  // nothing is legal: keep all, the rationale says so
    legal.resize(ctx.candidates.size());
    std::iota(legal.begin(), legal.end(), std::size_t{0});
  }
  std::size_t most = 0;
  for (std::size_t i : legal) most = std::max(most, ctx.candidates[i].mandatory_covered.size());
  std::vector<std::size_t> out;
  for (std::size_t i : legal) {
    if (ctx.candidates[i].mandatory_covered.size() == most) out.push_back(i);
  }
  return out;
}

inline Decision ArgminPolicy::decide(const DecisionContext& ctx) const {
  detail::require_candidates(ctx);
  std::size_t best = 0;
  for (std::size_t i = 1; i < ctx.candidates.size(); ++i) {
    const auto& a = ctx.candidates[i];
    const auto& b = ctx.candidates[best];
    if (std::tie(a.expected_time, a.traffic_lights) < std::tie(b.expected_time, b.traffic_lights)) {
      best = i;
    }
  }
  return {best, explain(ctx, best, name(), "least expected time")};
}

inline Decision RuleBasedPolicy::decide(const DecisionContext& ctx) const {
  detail::require_candidates(ctx);
  const auto allowed = admissible(ctx);
  std::size_t best = allowed.front();
  for (std::size_t i : allowed) {
    const auto& a = ctx.candidates[i];
    const auto& b = ctx.candidates[best];
    if (std::tie(a.expected_time, a.traffic_lights) < std::tie(b.expected_time, b.traffic_lights)) {
      best = i;
    }
  }
  const auto& c = ctx.candidates[best];
  std::string why =
      c.forbidden_hit.empty() ? "no forbidden edge" : "every candidate hits a forbidden edge";
  if (!ctx.preferences.mandatory.empty())
    why += ", covers " + std::to_string(c.mandatory_covered.size()) + " of " +
           std::to_string(ctx.preferences.mandatory.size()) + " mandatory edges";
  why += ", then least expected time";
  return {best, explain(ctx, best, name(), why)};
}

inline BayesianChoice BayesianPolicy::choose(const DecisionContext& ctx) const {
  detail::require_candidates(ctx);
  // The posterior is taken over the admissible candidates (the preferences are hard
  // constraints); the others get posterior 0.
  const auto allowed = admissible(ctx);
  BayesianChoice out{allowed.front(), scorer_.score(ctx.candidates, allowed, history_)};
  const auto& cs = ctx.candidates;
  for (std::size_t i : allowed) {
    const double p = out.scores[i].posterior, best = out.scores[out.chosen].posterior;
    if (p > best || (p == best && cs[i].expected_time < cs[out.chosen].expected_time)) {
      out.chosen = i;
    }
  }
  return out;
}

inline Decision BayesianPolicy::decide(const DecisionContext& ctx) const {
  BayesianChoice choice = choose(ctx);
  const std::vector<double> posterior = posteriors(choice.scores);
  Decision d{choice.chosen,
             explain(ctx, choice.chosen, name(),
                     "largest posterior " + detail::number(100 * posterior[choice.chosen]) + " %",
                     posterior)};
  d.rationale.scores = std::move(choice.scores);
  return d;
}

}  // namespace dynroute::decision
