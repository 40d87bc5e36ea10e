// The prompt a language model decides from: the decision in the shape of the paper's appendix
// (vehicle, junction, target, the alternative paths), with each path's predicted time, spread,
// traffic lights and Bayesian posterior, and the forbidden and mandatory edges.
//
// Contract
//   build_request(ctx, posterior): the system message states the task and the answer format;
//   the user message lists path1..pathN in candidate order. Times are rounded to whole seconds
//   and posteriors to two decimals, so that decisions whose numbers differ only below that
//   share a prompt (and a cached reply). `posterior` is by candidate (empty: not shown). The
//   same text is what --export-sft writes as a tuning record's prompt.
//   Checked: no candidates, or a posterior of another size, throws InvalidArgument.
//   Complexity: O(size of the text).
#pragma once

#include <cmath>
#include <cstdio>
#include <span>
#include <string>

#include "dynroute/core/error.hpp"
#include "dynroute/decision/context.hpp"
#include "dynroute/llm/backend.hpp"

namespace dynroute::llm {

LlmRequest build_request(const decision::DecisionContext& ctx, std::span<const double> posterior);

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

inline constexpr const char* system_prompt =
    "You choose the route of one vehicle in a road traffic simulation. Pick the path that gets "
    "it to its target edge soonest. Never pick a path that uses a forbidden edge, and pick one "
    "that uses the mandatory edges, whenever some path allows it. Reply with one JSON object: "
    "{\"choice\": <the path number>, \"reason\": \"<one short sentence>\"}.";

inline std::string edge_list(const std::vector<std::string>& edges) {
  std::string out = "[";
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (i > 0) out += ", ";
    out += edges[i];
  }
  return out + "]";
}

inline std::string seconds(double s) {
  if (!std::isfinite(s)) return "unknown";
  return std::to_string(std::llround(s)) + " s";
}

inline std::string path_line(const decision::Candidate& c, std::size_t i, const double* posterior) {
  std::string line = "- path" + std::to_string(i + 1) + ": " + edge_list(c.edges) +
                     "; expected time " + seconds(c.expected_time) + " (spread " +
                     seconds(std::sqrt(std::max(0.0, c.variance))) + "); " +
                     std::to_string(c.traffic_lights) + " traffic lights";
  if (posterior != nullptr) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", *posterior);
    line += "; posterior ";
    line += text;
  }
  return line + "\n";
}

}  // namespace detail

inline LlmRequest build_request(const decision::DecisionContext& ctx,
                                std::span<const double> posterior) {
  if (ctx.candidates.empty()) {
    throw InvalidArgument("build_request: vehicle '" + ctx.vehicle + "' has no candidates");
  }
  if (!posterior.empty() && posterior.size() != ctx.candidates.size()) {
    throw InvalidArgument("build_request: " + std::to_string(posterior.size()) +
                          " posteriors for " + std::to_string(ctx.candidates.size()) +
                          " candidates");
  }
  std::string user =
      "Vehicle " + ctx.vehicle + " has arrived at intersection " + ctx.next_junction.id + ".";
  if (!ctx.next_junction.type.empty()) {
    user += " The current properties of intersection " + ctx.next_junction.id + " are " +
            ctx.next_junction.type + ".";
  }
  user += " The target edge is " + ctx.target_edge + ".\nThere are several alternative paths:\n";
  for (std::size_t i = 0; i < ctx.candidates.size(); ++i) {
    user += detail::path_line(ctx.candidates[i], i, posterior.empty() ? nullptr : &posterior[i]);
  }
  user +=
      "Forbidden edges: " +
      (ctx.preferences.avoid.empty() ? "none" : detail::edge_list(ctx.preferences.avoid)) +
      ". Mandatory edges: " +
      (ctx.preferences.mandatory.empty() ? "none" : detail::edge_list(ctx.preferences.mandatory)) +
      ".\nWhich path should the vehicle take?";
  return {detail::system_prompt, std::move(user), ctx.candidates.size(), 240};
}

}  // namespace dynroute::llm
