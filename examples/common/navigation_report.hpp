// What the simulator drivers (dynroute-queue-sim, dynroute-sumo) share: the seeded choice of the
// controlled vehicles, one decision and one decision's outcome as JSON lines, the navigator's
// counters and the outcomes' summary as JSON, the control-then-update step, and percentiles.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "dynroute/core/random.hpp"
#include "dynroute/navigate/decision_outcomes.hpp"
#include "dynroute/navigate/options.hpp"

namespace driver_kit {

// Each vehicle with probability `penetration`, drawn in the given (file) order with the seed: the
// same vehicles for every policy (the queue simulator's rule, which knows its demand).
inline std::unordered_set<std::string> draw_controlled(const std::vector<std::string>& vehicles,
                                                       double penetration, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution pick(penetration);
  std::unordered_set<std::string> out;
  for (const auto& v : vehicles) {
    if (pick(rng)) out.insert(v);
  }
  return out;
}

// Whether vehicle `id` is drawn for control: a seeded hash of its id (FNV-1a, then SplitMix64)
// as a uniform number in [0, 1), below `penetration`. It needs nothing but the id, so a driver
// decides at departure, the same vehicles in every mode, without reading the demand.
inline bool picked(std::string_view id, double penetration, std::uint64_t seed) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : id) h = (h ^ c) * 1099511628211ull;
  const std::uint64_t x = dynroute::detail::splitmix64(h ^ dynroute::detail::splitmix64(seed));
  return static_cast<double>(x >> 11) * 0x1.0p-53 < penetration;
}

inline nlohmann::json decision_json(const dynroute::navigate::DecisionRecord& r) {
  const auto& scores = r.decision.rationale.scores;  // by candidate, when the policy scored them
  nlohmann::json candidates = nlohmann::json::array();
  for (std::size_t i = 0; i < r.context.candidates.size(); ++i) {
    const auto& c = r.context.candidates[i];
    nlohmann::json one = {{"edges", c.edges},
                          {"expected_time", c.expected_time},
                          {"coordination_delay", c.coordination_delay}};
    if (i < scores.size()) one["posterior"] = scores[i].posterior;
    candidates.push_back(std::move(one));
  }
  nlohmann::json out = {{"time", r.time},
                        {"vehicle", r.vehicle},
                        {"edge", r.context.current_edge},
                        {"target", r.context.target_edge},
                        {"chosen", r.decision.chosen},
                        {"applied", r.applied},
                        {"policy", r.decision.rationale.policy},
                        {"fallbacks", r.decision.rationale.fallbacks},
                        {"candidates", std::move(candidates)},
                        {"rationale", r.decision.rationale.text}};
  if (!r.decision.rationale.model_reason.empty()) {
    out["model_reason"] = r.decision.rationale.model_reason;
  }
  return out;
}

// {"p50", "p95", "max"} of the samples (0 for none).
inline nlohmann::json percentiles(std::vector<double> samples) {
  if (samples.empty()) return {{"p50", 0}, {"p95", 0}, {"max", 0}};
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double q) {
    return samples[std::min(samples.size() - 1, static_cast<std::size_t>(q * samples.size()))];
  };
  return {{"p50", at(0.5)}, {"p95", at(0.95)}, {"max", samples.back()}};
}

// A number, or null where it is NaN (JSON has none).
inline nlohmann::json number_or_null(double x) {
  return std::isnan(x) ? nlohmann::json() : nlohmann::json(x);
}

// One decision's outcome, as a line of outcomes.jsonl ("decision" is its line in decisions.jsonl,
// from 0).
inline nlohmann::json outcome_json(const dynroute::navigate::DecisionOutcome& o,
                                   const std::string& target_edge) {
  return {{"decision", o.decision},
          {"vehicle", o.vehicle},
          {"target", target_edge},
          {"status", dynroute::navigate::status_name(o.status)},
          {"applied", o.applied},
          {"decided_at", o.decided_at},
          {"left_at", number_or_null(o.left_at)},
          {"resolved_at", o.resolved_at},
          {"realised_s", o.realised_s()},
          {"travel_s", number_or_null(o.travel_s())},
          {"expected_s", o.expected_s}};
}

// The outcomes' counts by status, and for the reached ones how far the time driven was from the
// chosen candidate's expected time (travel_s - expected_s: its mean, its size's percentiles), as
// metrics.json's "outcomes".
inline nlohmann::json outcomes_json(const dynroute::navigate::OutcomeSummary& s) {
  nlohmann::json by_status;
  for (std::size_t i = 0; i < s.by_status.size(); ++i) {
    by_status[dynroute::navigate::status_name(static_cast<dynroute::navigate::OutcomeStatus>(i))] =
        s.by_status[i];
  }
  std::vector<double> absolute;
  double sum = 0;
  for (const double e : s.errors_s) {
    absolute.push_back(std::abs(e));
    sum += e;
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, s.errors_s.size()));
  return {{"by_status", by_status},
          {"travel_minus_expected_s", {{"mean", sum / n}, {"abs", percentiles(absolute)}}}};
}

// The navigator's counters, as metrics.json's "decisions" in every driver.
inline nlohmann::json decisions_json(const dynroute::navigate::NavigatorStats& s) {
  return {{"count", s.decisions},
          {"applied", s.applied},
          {"refused", s.refused},
          {"single_route", s.single_route},
          {"one_way_on", s.one_way_on},
          {"unchanged", s.unchanged},
          {"unroutable", s.unroutable},
          {"vanished", s.vanished},
          {"held", s.held},
          {"left_out",
           {{"saturated", s.left_out.saturated},
            {"looping", s.left_out.looping},
            {"turning", s.left_out.turning}}}};
}

// The navigator's releases by cause, and each released vehicle, as metrics.json's "released".
inline nlohmann::json released_json(const dynroute::navigate::NavigatorStats& s,
                                    const std::vector<dynroute::navigate::VehicleError>& errors) {
  nlohmann::json by_cause = nlohmann::json::object(), vehicles = nlohmann::json::array();
  for (std::size_t i = 0; i < dynroute::navigate::release_cause_count; ++i) {
    by_cause[dynroute::navigate::cause_name(static_cast<dynroute::navigate::ReleaseCause>(i))] =
        s.released[i];
  }
  for (const auto& e : errors) {
    vehicles.push_back({{"vehicle", e.vehicle},
                        {"time", e.time},
                        {"cause", dynroute::navigate::cause_name(e.cause)},
                        {"edges", e.edges},
                        {"message", e.message}});
  }
  return {{"by_cause", by_cause}, {"vehicles", vehicles}};
}

// Puts the vehicles that departed in the step and that `controls(name)` under control, then
// updates.
template <class Nav, class Names, class Controls>
void control_and_update(Nav& nav, const Names& departed, const Controls& controls) {
  for (const std::string& name : departed) {
    if (controls(name)) nav.control(name);
  }
  nav.update();
}

}  // namespace driver_kit
