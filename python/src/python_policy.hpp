// PythonPolicy: a Python callable as a decision::DecisionPolicy, validated and with a fallback as
// the LLM policy has them. How an RL agent or any Python code decides for the navigator.
//
// Contract
//   decide(ctx): scores the candidates with a BayesianPolicy, then calls the callable with a
//   PolicyInput (the context: vehicle, time, edges, junction, candidates with their features; the
//   posterior, the Bayesian choice, the rankings and the admissible candidates). It may return an
//   index, (index, reason) or {"choice": index, "reason": text}. An index that is admissible
//   (decision::admissible: no forbidden edge, the most mandatory edges) is the decision: policy
//   "python:NAME", rationale from decision::explain with the posterior, the reason in
//   Rationale::model_reason and the text. Otherwise the rule-based policy decides, its
//   rationale's fallbacks beginning with "python: CAUSE: what happened", and the cause is
//   counted: raised (the callable raised), bad_return (not one of the three shapes),
//   out_of_range, illegal. KeyboardInterrupt and SystemExit pass through.
//   Called with the GIL held, on the navigator's thread (threads = 1).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/decision/rationale.hpp"
#include "graph.hpp"

namespace dynroute::python {

namespace py = pybind11;

// What the callable is given: the context and the Bayesian scores beside it.
struct PolicyInput {
  decision::DecisionContext context;
  std::vector<double> posterior;
  std::size_t bayes_choice = 0;
  std::vector<std::size_t> admissible;
  std::vector<decision::CriterionRanking> rankings;
};

enum class PythonFailure { raised, bad_return, out_of_range, illegal, count };

inline const char* failure_name(PythonFailure f) {
  switch (f) {
    case PythonFailure::raised:
      return "raised";
    case PythonFailure::bad_return:
      return "bad_return";
    case PythonFailure::out_of_range:
      return "out_of_range";
    case PythonFailure::illegal:
      return "illegal";
    case PythonFailure::count:
      break;
  }
  return "?";
}

struct PythonPolicyStats {
  std::size_t decisions = 0, by_policy = 0, agree_with_bayes = 0;
  std::array<std::size_t, static_cast<std::size_t>(PythonFailure::count)> fallbacks{};
};

class PythonPolicy {
 public:
  PythonPolicy(py::object callable, std::string name)
      : callable_(std::move(callable)), name_("python:" + std::move(name)) {
    if (!PyCallable_Check(callable_.ptr())) {
      throw InvalidArgument("CallablePolicy: expected a callable, got " +
                            py::str(py::type::of(callable_)).cast<std::string>());
    }
  }

  decision::Decision decide(const decision::DecisionContext& ctx);
  const PythonPolicyStats& stats() const noexcept { return stats_; }
  const std::string& name() const noexcept { return name_; }

 private:
  struct Choice {
    std::optional<std::size_t> index;
    std::string reason;
  };
  // A failure of the callable's answer: its cause and what happened.
  struct Failed {
    PythonFailure cause;
    std::string message;
  };
  static Choice read_choice(const py::object& answer);
  decision::Decision fall_back(const decision::DecisionContext& ctx, const Failed& why);

  py::object callable_;
  std::string name_;
  decision::BayesianPolicy bayes_;
  decision::RuleBasedPolicy fallback_;
  PythonPolicyStats stats_;
};

static_assert(decision::DecisionPolicy<PythonPolicy>);

// The policy's counts as metrics.json's "python_policy" holds them (and CallablePolicy.stats).
inline nlohmann::json stats_json(const PythonPolicy& p) {
  const PythonPolicyStats& s = p.stats();
  nlohmann::json fallbacks;
  std::size_t total = 0;
  for (std::size_t i = 0; i < s.fallbacks.size(); ++i) {
    fallbacks[failure_name(static_cast<PythonFailure>(i))] = s.fallbacks[i];
    total += s.fallbacks[i];
  }
  return {{"name", p.name()},         {"decisions", s.decisions},
          {"by_policy", s.by_policy}, {"agree_with_bayes", s.agree_with_bayes},
          {"fallbacks", fallbacks},   {"fallback_total", total}};
}

// ---------------------------------------------------------------------------------------------
// Implementation

inline PythonPolicy::Choice PythonPolicy::read_choice(const py::object& answer) {
  const auto index_of = [](const py::handle& h) -> std::optional<std::size_t> {
    const std::optional<PyIndex> i = as_index(h);
    if (!i) return std::nullopt;
    if (!i->fits || i->value < 0) return std::numeric_limits<std::size_t>::max();  // out of range
    return static_cast<std::size_t>(i->value);
  };

  if (py::isinstance<py::dict>(answer)) {
    const py::dict d = answer;
    if (!d.contains("choice")) return {};
    return {index_of(d["choice"]),
            d.contains("reason") ? py::str(d["reason"]).cast<std::string>() : std::string()};
  }
  if (py::isinstance<py::tuple>(answer) && py::len(answer) == 2) {
    const py::tuple t = answer;
    return {index_of(t[0]), py::str(t[1]).cast<std::string>()};
  }
  return {index_of(answer), ""};
}

inline decision::Decision PythonPolicy::decide(const decision::DecisionContext& ctx) {
  decision::detail::require_candidates(ctx);
  ++stats_.decisions;
  const decision::BayesianChoice bayes = bayes_.choose(ctx);
  PolicyInput input{ctx, {}, bayes.chosen, decision::admissible(ctx), {}};
  for (const decision::CandidateScore& s : bayes.scores) input.posterior.push_back(s.posterior);
  input.rankings = decision::rationale_data(ctx, bayes.chosen, "bayes", input.posterior).rankings;
  Choice choice;
  try {
    choice = read_choice(callable_(input));
  } catch (py::error_already_set& e) {
    if (e.matches(PyExc_KeyboardInterrupt) || e.matches(PyExc_SystemExit)) throw;
    return fall_back(ctx, {PythonFailure::raised, py::str(e.value()).cast<std::string>()});
  }
  if (!choice.index) {
    return fall_back(ctx, {PythonFailure::bad_return,
                           "expected an index, (index, reason) or {'choice': index}"});
  }
  const std::size_t i = *choice.index;
  if (i >= ctx.candidates.size()) {
    return fall_back(ctx, {PythonFailure::out_of_range, "choice out of range: there are " +
                                                            std::to_string(ctx.candidates.size()) +
                                                            " candidates"});
  }
  if (std::find(input.admissible.begin(), input.admissible.end(), i) == input.admissible.end()) {
    return fall_back(ctx, {PythonFailure::illegal, "path" + std::to_string(i + 1) +
                                                       " breaks the preferences (forbidden or "
                                                       "mandatory edges) while another does not"});
  }
  decision::Decision d{
      i, decision::explain(ctx, i, name_, "the Python policy's choice", input.posterior)};
  d.rationale.model_reason = choice.reason;
  if (!choice.reason.empty()) d.rationale.text += " The policy's reason: " + choice.reason;
  ++stats_.by_policy;
  if (i == bayes.chosen) ++stats_.agree_with_bayes;
  return d;
}

inline decision::Decision PythonPolicy::fall_back(const decision::DecisionContext& ctx,
                                                  const Failed& why) {
  decision::Decision d = fallback_.decide(ctx);
  d.rationale.fallbacks.insert(
      d.rationale.fallbacks.begin(),
      "python: " + std::string(failure_name(why.cause)) + ": " + why.message);
  ++stats_.fallbacks[static_cast<std::size_t>(why.cause)];
  return d;
}

}  // namespace dynroute::python
