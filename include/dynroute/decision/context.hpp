// What a decision is made from (DecisionContext) and what it returns (Decision with its Rationale).
// Plain data: no simulator, no HTTP, no graph searches.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "dynroute/core/ids.hpp"

namespace dynroute::decision {

// One candidate route from the current edge to the target, with every feature a policy may use.
struct Candidate {
  std::vector<NodeId> nodes;       // the route in the turn graph, current edge first
  std::vector<std::string> edges;  // its SUMO edge ids (for rationale and logs)
  double expected_time = 0;        // s, predicted (arrival-time aware)
  double variance = 0;             // s^2
  // Draws of the route's time, the same number for every candidate of a decision, drawn with
  // common random numbers (shared edges share draws); empty where no predictor gave them.
  std::vector<double> time_samples;
  double length = 0;       // m
  int traffic_lights = 0;  // signalised junctions crossed
  double static_cost = 0;  // s, free-flow cost (for the prior)
  // s of load-dependent delay from other vehicles' booked routes (the navigator's coordination),
  // included in expected_time and time_samples; 0 without coordination.
  double coordination_delay = 0;
  std::vector<std::string> forbidden_hit;      // preference.avoid edges on this route
  std::vector<std::string> mandatory_covered;  // preference.mandatory edges on this route
};

struct Junction {
  std::string id;
  std::string type;  // SUMO junction type, e.g. traffic_light_right_on_red
  bool traffic_light = false;
};

struct Preferences {
  std::vector<std::string> mandatory;  // edges the route must use
  std::vector<std::string> avoid;      // edges the route must not use (closures, emergencies)
};

struct DecisionContext {
  std::string vehicle;
  std::string current_edge;
  Junction next_junction;
  std::string target_edge;
  std::vector<Candidate> candidates;
  Preferences preferences;
  double time = 0;  // simulation time, s
};

// How the candidates compare on one criterion: order[0] is the best candidate.
struct CriterionRanking {
  std::string criterion;  // "expected time", "traffic lights", "posterior", ...
  std::vector<std::size_t> order;
  std::vector<double> values;  // by candidate index
};

struct Violation {
  std::size_t candidate;
  std::string kind;  // "forbidden edge" or "mandatory edge missing"
  std::string edge;
};

// Why a candidate was not chosen: how much worse it is than the chosen one, per criterion.
struct Counterfactual {
  std::size_t candidate;
  double extra_time = 0;  // s, expected_time - chosen's
  int extra_lights = 0;
  double posterior_gap = 0;  // chosen's posterior - this one's
  std::string reason;        // the deciding criterion, in words
};

// The Bayesian terms of one candidate (natural logs; the posterior sums to 1 over candidates).
struct CandidateScore {
  double log_prior = 0;
  double log_likelihood = 0;
  double posterior = 0;
};

struct Rationale {
  std::string policy;                  // which policy decided (after any fallbacks)
  std::vector<CandidateScore> scores;  // by candidate, when the policy computed them
  std::vector<CriterionRanking> rankings;
  std::vector<Violation> violations;
  std::vector<Counterfactual> rejected;
  std::vector<std::string> fallbacks;  // "policy: why it failed", in order tried
  std::string text;                    // one paragraph, like the paper's appendix
  std::string model_reason;            // a language model's own reason, when one decided
};

struct Decision {
  std::size_t chosen = 0;
  Rationale rationale;
};

}  // namespace dynroute::decision
