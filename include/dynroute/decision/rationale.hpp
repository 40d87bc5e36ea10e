// The rationale of a decision: first its data (rankings per criterion, violations of the
// preferences, counterfactuals for the rejected candidates), then its text, built from that data
// alone, in the shape of the paper's appendix.
//
// Contract
//   explain(ctx, chosen, policy, deciding_reason, posterior) = rationale_data(...) with its text
//   from rationale_text(...). posterior holds one value per candidate, or none (a policy that
//   computed no posterior).
//   rationale_data: rankings "expected time", "traffic lights", and "posterior" (largest first)
//   where any candidate's posterior is above 0; a violation per forbidden edge a candidate uses and
//   per mandatory edge it misses; for every candidate but the chosen one, its extra time, lights
//   and posterior gap against the chosen one, and the first criterion that tells them apart
//   (forbidden edge, mandatory edges, time, lights, posterior, else the order).
//   rationale_text names paths path1, path2, ... by candidate index; orders read best first:
//   "path1 < path2 = path3" for time and lights, "path2 > path1" for the posterior.
//   Checked: nothing (the policies call it with a valid index); strings are SUMO ids.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dynroute/decision/context.hpp"

namespace dynroute::decision {

Rationale rationale_data(const DecisionContext& ctx, std::size_t chosen, std::string policy,
                         std::span<const double> posterior = {});
std::string rationale_text(const DecisionContext& ctx, const Rationale& r, std::size_t chosen,
                           const std::string& deciding_reason);
inline Rationale explain(const DecisionContext& ctx, std::size_t chosen, std::string policy,
                         const std::string& deciding_reason,
                         std::span<const double> posterior = {}) {
  Rationale r = rationale_data(ctx, chosen, std::move(policy), posterior);
  r.text = rationale_text(ctx, r, chosen, deciding_reason);
  return r;
}

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

inline std::string path_name(std::size_t i) {
  std::string s = "path";
  s += std::to_string(i + 1);
  return s;
}

inline std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", x);
  return buf;
}

// "path1 < path2 = path3" for values by candidate, best first; `worse` separates a candidate from
// the next one down (" < " where smaller is better, " > " for the posterior).
inline std::string order_text(const CriterionRanking& r, const char* worse = " < ") {
  std::string s;
  for (std::size_t k = 0; k < r.order.size(); ++k) {
    if (k > 0) {
      const double a = r.values[r.order[k - 1]], b = r.values[r.order[k]];
      s += std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)) ? " = " : worse;
    }
    s += path_name(r.order[k]);
  }
  return s;
}

inline CriterionRanking rank(std::string criterion, std::vector<double> values) {
  CriterionRanking r{std::move(criterion), std::vector<std::size_t>(values.size()),
                     std::move(values)};
  std::iota(r.order.begin(), r.order.end(), std::size_t{0});
  std::stable_sort(r.order.begin(), r.order.end(),
                   [&](std::size_t a, std::size_t b) { return r.values[a] < r.values[b]; });
  return r;
}

// The posterior of candidate i, as the rationale reads it (0 where none was computed).
inline double posterior_of(std::span<const double> posterior, std::size_t i) {
  return i < posterior.size() ? posterior[i] : 0.0;
}

inline std::vector<Violation> violations(const DecisionContext& ctx) {
  std::vector<Violation> out;
  const auto& cs = ctx.candidates;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    for (const auto& e : cs[i].forbidden_hit) out.push_back({i, "forbidden edge", e});
    for (const auto& m : ctx.preferences.mandatory) {
      if (std::find(cs[i].mandatory_covered.begin(), cs[i].mandatory_covered.end(), m) ==
          cs[i].mandatory_covered.end()) {
        out.push_back({i, "mandatory edge missing", m});
      }
    }
  }
  return out;
}

// The first criterion on which `other` loses to `best`, in words.
inline std::string rejection_reason(const Candidate& other, const Candidate& best,
                                    const Counterfactual& cf) {
  if (!other.forbidden_hit.empty() && best.forbidden_hit.empty()) {
    return "uses forbidden edge " + other.forbidden_hit.front();
  }
  if (other.mandatory_covered.size() < best.mandatory_covered.size()) {
    return "misses mandatory edges";
  }
  if (cf.extra_time > 0) return number(cf.extra_time) + " s slower";
  if (cf.extra_lights > 0) return std::to_string(cf.extra_lights) + " more traffic lights";
  if (cf.posterior_gap > 0) return "lower posterior";
  return "tie, broken by order";
}

inline std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s;
}

// The forbidden edges any candidate uses, each once, in order of appearance.
inline std::vector<std::string> forbidden_edges_used(const DecisionContext& ctx) {
  std::vector<std::string> edges;
  for (const auto& c : ctx.candidates) {
    for (const auto& e : c.forbidden_hit) {
      if (std::find(edges.begin(), edges.end(), e) == edges.end()) edges.push_back(e);
    }
  }
  return edges;
}

}  // namespace detail

inline Rationale rationale_data(const DecisionContext& ctx, std::size_t chosen, std::string policy,
                                std::span<const double> posterior) {
  Rationale r;
  r.policy = std::move(policy);
  const auto& cs = ctx.candidates;
  std::vector<double> time, lights, post;
  bool have_posterior = false;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const double p = detail::posterior_of(posterior, i);
    time.push_back(cs[i].expected_time);
    lights.push_back(cs[i].traffic_lights);
    post.push_back(-p);
    have_posterior = have_posterior || p > 0;
  }
  r.rankings.push_back(detail::rank("expected time", time));
  r.rankings.push_back(detail::rank("traffic lights", lights));
  if (have_posterior) r.rankings.push_back(detail::rank("posterior", post));
  r.violations = detail::violations(ctx);
  const Candidate& best = cs[chosen];
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (i == chosen) continue;
    Counterfactual cf{i, cs[i].expected_time - best.expected_time,
                      cs[i].traffic_lights - best.traffic_lights, post[i] - post[chosen], ""};
    cf.reason = detail::rejection_reason(cs[i], best, cf);
    r.rejected.push_back(std::move(cf));
  }
  return r;
}

inline std::string rationale_text(const DecisionContext& ctx, const Rationale& r,
                                  std::size_t chosen, const std::string& deciding_reason) {
  std::string t = "Vehicle " + ctx.vehicle + " is approaching junction " + ctx.next_junction.id;
  if (!ctx.next_junction.type.empty()) t += " (" + ctx.next_junction.type + ")";
  t += " with target edge " + ctx.target_edge +
       ". Total time: " + detail::order_text(r.rankings[0]) +
       ". Traffic light count: " + detail::order_text(r.rankings[1]) + ". Error edges: ";
  const std::vector<std::string> errors = detail::forbidden_edges_used(ctx);
  t += errors.empty() ? "none" : detail::joined(errors);
  t += ".";
  if (!ctx.preferences.mandatory.empty()) {
    t += " Mandatory path: " + detail::joined(ctx.preferences.mandatory) + ".";
  }
  if (r.rankings.size() > 2) t += " Posterior: " + detail::order_text(r.rankings[2], " > ") + ".";
  t += " Taking all factors into consideration, " + detail::path_name(chosen) + " is selected (" +
       deciding_reason + ", expected " + detail::number(ctx.candidates[chosen].expected_time) +
       " s)";
  for (const auto& cf : r.rejected) t += "; " + detail::path_name(cf.candidate) + " " + cf.reason;
  t += ".";
  return t;
}

}  // namespace dynroute::decision
