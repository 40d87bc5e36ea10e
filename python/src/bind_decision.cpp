// What a Python policy is given: dynroute.PolicyInput and the decision layer's plain data
// (Candidate, Junction, Preferences, CriterionRanking), read-only copies.
#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "graph.hpp"
#include "python_policy.hpp"

namespace dynroute::python {
namespace {

decision::Candidate make_candidate(std::vector<std::string> edges, double expected_time,
                                   double variance, double length, int traffic_lights,
                                   double static_cost, std::vector<double> time_samples) {
  decision::Candidate c;
  c.edges = std::move(edges);
  c.expected_time = expected_time;
  c.variance = variance;
  c.length = length;
  c.traffic_lights = traffic_lights;
  c.static_cost = static_cost;
  c.time_samples = std::move(time_samples);
  return c;
}

// A context built in Python: each candidate's forbidden and mandatory edges found from the
// preferences, as the navigator's candidate builder finds them.
decision::DecisionContext make_context(std::string vehicle, std::string current_edge,
                                       std::string target_edge,
                                       std::vector<decision::Candidate> candidates,
                                       std::vector<std::string> mandatory,
                                       std::vector<std::string> avoid, double time) {
  decision::DecisionContext ctx;
  ctx.vehicle = std::move(vehicle);
  ctx.current_edge = std::move(current_edge);
  ctx.target_edge = std::move(target_edge);
  ctx.preferences = {std::move(mandatory), std::move(avoid)};
  ctx.time = time;
  for (decision::Candidate& c : candidates) {
    c.forbidden_hit.clear();
    c.mandatory_covered.clear();
    for (const std::string& e : c.edges) {
      const auto has = [&](const std::vector<std::string>& list) {
        return std::find(list.begin(), list.end(), e) != list.end();
      };
      if (has(ctx.preferences.avoid)) c.forbidden_hit.push_back(e);
      if (has(ctx.preferences.mandatory)) c.mandatory_covered.push_back(e);
    }
  }
  ctx.candidates = std::move(candidates);
  return ctx;
}

void bind_candidate(py::module_& m) {
  using decision::Candidate;
  py::class_<Candidate>(m, "Candidate", R"doc(
One candidate route of a decision, with every feature a policy may use (see PolicyInput).

>>> c = dynroute.Candidate(["E0", "E1"], expected_time=42.0, traffic_lights=1)
>>> c.expected_time, c.edges
(42.0, ['E0', 'E1'])
)doc")
      .def(py::init(&make_candidate), py::arg("edges"), py::arg("expected_time"),
           py::arg("variance") = 0.0, py::arg("length") = 0.0, py::arg("traffic_lights") = 0,
           py::arg("static_cost") = 0.0, py::arg("time_samples") = std::vector<double>{})
      .def_readonly("edges", &Candidate::edges,
                    "The route's SUMO edge ids, the current edge first.")
      .def_readonly("expected_time", &Candidate::expected_time,
                    "Predicted seconds to the target (arrival-time aware: signals, queues).")
      .def_readonly("variance", &Candidate::variance, "Variance of that time, s^2.")
      .def_property_readonly(
          "time_samples", [](const Candidate& c) { return to_numpy(c.time_samples); },
          "Draws of the route's time (common random numbers across the candidates).")
      .def_readonly("length", &Candidate::length, "Metres.")
      .def_readonly("traffic_lights", &Candidate::traffic_lights, "Signalised junctions crossed.")
      .def_readonly("static_cost", &Candidate::static_cost, "Free-flow seconds (the prior's).")
      .def_readonly("coordination_delay", &Candidate::coordination_delay,
                    "Seconds of delay from other vehicles' booked routes (0 without "
                    "coordination).")
      .def_readonly("forbidden_hit", &Candidate::forbidden_hit,
                    "The avoided edges this route uses.")
      .def_readonly("mandatory_covered", &Candidate::mandatory_covered,
                    "The mandatory edges this route uses.");
}

void bind_context_parts(py::module_& m) {
  py::class_<decision::Junction>(m, "Junction", R"doc(
The junction a decision is made before: its SUMO id and type, and whether it is signalised.

>>> dynroute.Junction().traffic_light
False
)doc")
      .def(py::init<>())
      .def_readonly("id", &decision::Junction::id, "SUMO junction id.")
      .def_readonly("type", &decision::Junction::type, "SUMO junction type.")
      .def_readonly("traffic_light", &decision::Junction::traffic_light, "Whether signalised.");
  py::class_<decision::Preferences>(m, "Preferences", R"doc(
The vehicle's preferences: edges its route must use and edges it must not use.

>>> dynroute.Preferences().avoid
[]
)doc")
      .def(py::init<>())
      .def_readonly("mandatory", &decision::Preferences::mandatory, "Edges the route must use.")
      .def_readonly("avoid", &decision::Preferences::avoid, "Edges the route must not use.");
  py::class_<decision::CriterionRanking>(m, "CriterionRanking", R"doc(
How the candidates compare on one criterion: `order[0]` is the best candidate's index, `values`
the criterion's value by candidate.

>>> dynroute.CriterionRanking().order
[]
)doc")
      .def(py::init<>())
      .def_readonly("criterion", &decision::CriterionRanking::criterion,
                    "'expected time', 'traffic lights', 'posterior', ...")
      .def_readonly("order", &decision::CriterionRanking::order, "Candidate indices, best first.")
      .def_readonly("values", &decision::CriterionRanking::values, "By candidate index.");
}

void bind_policy_input(py::module_& m) {
  const auto ctx = [](auto member) {
    return [member](const PolicyInput& in) { return in.context.*member; };
  };
  using decision::DecisionContext;
  py::class_<PolicyInput>(m, "PolicyInput", R"doc(
What a Python policy is called with at each decision: the vehicle, the time, its edge, the next
junction, the target edge, the candidates (Candidate, with their features), the preferences, and
the Bayesian policy's view: `posterior` (by candidate), `bayes_choice`, `rankings` (one
CriterionRanking per criterion) and `admissible` (the candidates that respect the preferences; a
choice outside them falls back). A policy returns an index, (index, reason) or
{"choice": index, "reason": text}.

>>> def shortest_expected(decision):
...     return min(decision.admissible, key=lambda i: decision.candidates[i].expected_time)
>>> ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E5", "E9"], 60.0),
...     dynroute.Candidate(["E0", "E7", "E9"], 75.0)])
>>> dynroute.CallablePolicy(shortest_expected, "shortest").decide(ctx).chosen
0
)doc")
      .def_property_readonly("vehicle", ctx(&DecisionContext::vehicle), "SUMO vehicle id.")
      .def_property_readonly("time", ctx(&DecisionContext::time), "Simulation time, s.")
      .def_property_readonly("current_edge", ctx(&DecisionContext::current_edge),
                             "The edge the vehicle is on.")
      .def_property_readonly("target_edge", ctx(&DecisionContext::target_edge),
                             "The end of the segment decided now (on the vehicle's plan).")
      .def_property_readonly("junction", ctx(&DecisionContext::next_junction),
                             "The junction ahead (a Junction).")
      .def_property_readonly("candidates", ctx(&DecisionContext::candidates),
                             "The candidate routes (list of Candidate).")
      .def_property_readonly("preferences", ctx(&DecisionContext::preferences),
                             "The vehicle's Preferences.")
      .def_property_readonly(
          "posterior", [](const PolicyInput& in) { return to_numpy(in.posterior); },
          "The Bayesian posterior by candidate (sums to 1 over the admissible ones).")
      .def_readonly("bayes_choice", &PolicyInput::bayes_choice,
                    "The candidate the Bayesian policy would choose.")
      .def_readonly("admissible", &PolicyInput::admissible,
                    "Indices of the candidates that respect the preferences.")
      .def_readonly("rankings", &PolicyInput::rankings,
                    "One CriterionRanking per criterion (expected time, traffic lights, ...).")
      .def_readonly("context", &PolicyInput::context, "The DecisionContext itself.")
      .def("__repr__", [](const PolicyInput& in) {
        return "<dynroute.PolicyInput: vehicle '" + in.context.vehicle + "' at " +
               std::to_string(in.context.time) + " s, " +
               std::to_string(in.context.candidates.size()) + " candidates>";
      });
}

void bind_context(py::module_& m) {
  using decision::DecisionContext;
  py::class_<DecisionContext>(m, "DecisionContext", R"doc(
What a policy decides from: the vehicle, its edge, the target edge, the candidates, the
preferences (mandatory and avoided edges; each candidate's hits are found from them) and the time.
The navigator makes one at every decision; make your own to try policies.

>>> ctx = dynroute.DecisionContext("veh0", "E0", "E9", [
...     dynroute.Candidate(["E0", "E5", "E9"], expected_time=60.0, traffic_lights=2),
...     dynroute.Candidate(["E0", "E7", "E9"], expected_time=75.0, traffic_lights=1)],
...     avoid=["E5"])
>>> [c.forbidden_hit for c in ctx.candidates]
[['E5'], []]
)doc")
      .def(py::init(&make_context), py::arg("vehicle"), py::arg("current_edge"),
           py::arg("target_edge"), py::arg("candidates"),
           py::arg("mandatory") = std::vector<std::string>{},
           py::arg("avoid") = std::vector<std::string>{}, py::arg("time") = 0.0)
      .def_readonly("vehicle", &DecisionContext::vehicle, "SUMO vehicle id.")
      .def_readonly("current_edge", &DecisionContext::current_edge, "The vehicle's edge.")
      .def_readonly("target_edge", &DecisionContext::target_edge, "The segment's end.")
      .def_readonly("candidates", &DecisionContext::candidates, "The candidate routes.")
      .def_readonly("preferences", &DecisionContext::preferences, "Mandatory and avoided edges.")
      .def_readonly("junction", &DecisionContext::next_junction, "The junction ahead.")
      .def_readonly("time", &DecisionContext::time, "Simulation time, s.");
}

py::array_t<double> posterior_of(const decision::Rationale& r) {
  std::vector<double> p;
  for (const decision::CandidateScore& s : r.scores) p.push_back(s.posterior);
  return to_numpy(p);
}

void bind_decision_result(py::module_& m) {
  using decision::Decision;
  py::class_<Decision>(m, "Decision", R"doc(
A policy's answer: the chosen candidate's index and why (the rationale's text, the policy that
decided after any fallbacks, the fallbacks tried, the posterior and the rankings).

>>> ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E9"], 30.0)])
>>> d = dynroute.RuleBasedPolicy().decide(ctx)
>>> d.chosen, d.policy
(0, 'rules')
)doc")
      .def_readonly("chosen", &Decision::chosen, "Index of the chosen candidate.")
      .def_property_readonly(
          "policy", [](const Decision& d) { return d.rationale.policy; },
          "The policy that decided (after any fallbacks).")
      .def_property_readonly(
          "text", [](const Decision& d) { return d.rationale.text; },
          "The rationale, one paragraph.")
      .def_property_readonly(
          "fallbacks", [](const Decision& d) { return d.rationale.fallbacks; },
          "'policy: why it failed', in the order tried.")
      .def_property_readonly(
          "reason", [](const Decision& d) { return d.rationale.model_reason; },
          "A model's or Python policy's own reason, if it gave one.")
      .def_property_readonly(
          "posterior", [](const Decision& d) { return posterior_of(d.rationale); },
          "The posterior by candidate, where the policy computed one (else empty).")
      .def_property_readonly(
          "rankings", [](const Decision& d) { return d.rationale.rankings; },
          "One CriterionRanking per criterion.");
}

template <class Policy>
void bind_library_policy(py::module_& m, const char* name, const char* doc) {
  py::class_<Policy>(m, name, doc)
      .def(py::init<>())
      .def(
          "decide", [](Policy& p, const decision::DecisionContext& ctx) { return p.decide(ctx); },
          py::arg("context"), "The Decision for a context.");
}

py::object python_policy_stats(const PythonPolicy& p) {
  return py::module_::import("json").attr("loads")(stats_json(p).dump());
}

void bind_policies(py::module_& m) {
  bind_library_policy<decision::ArgminPolicy>(m, "ArgminPolicy", R"doc(
The least expected time (ties: fewer traffic lights, then the lower index); it ignores the
preferences, which the rationale still reports.

>>> ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E5", "E9"], 60.0),
...     dynroute.Candidate(["E0", "E7", "E9"], 75.0)], avoid=["E5"])
>>> dynroute.ArgminPolicy().decide(ctx).chosen
0
)doc");
  bind_library_policy<decision::RuleBasedPolicy>(m, "RuleBasedPolicy", R"doc(
Lexicographic: no forbidden edge if some candidate has none, then the most mandatory edges, then
expected time, then traffic lights, then the index.

>>> ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E5", "E9"], 60.0),
...     dynroute.Candidate(["E0", "E7", "E9"], 75.0)], avoid=["E5"])
>>> dynroute.RuleBasedPolicy().decide(ctx).chosen
1
)doc");
  bind_library_policy<decision::BayesianPolicy>(m, "BayesianPolicy", R"doc(
The largest posterior among the candidates the preferences allow: a prior from the free-flow
costs, a likelihood from each candidate's predicted time and its draws.

>>> ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E5", "E9"], 60.0),
...     dynroute.Candidate(["E0", "E7", "E9"], 75.0)])
>>> d = dynroute.BayesianPolicy().decide(ctx)
>>> d.chosen, round(float(d.posterior.sum()), 6)
(0, 1.0)
)doc");
  py::class_<PythonPolicy>(m, "CallablePolicy", R"doc(
A Python callable as a policy, validated and with a fallback, exactly as dynroute.sumo.Navigator
runs it: the callable gets a PolicyInput and returns an index, (index, reason) or
{"choice": index, "reason": text}; when it raises, or returns something else, an index out of
range or one the preferences forbid, the rule-based policy decides and `stats` counts the cause.

>>> ctx = dynroute.DecisionContext("v", "E0", "E9", [dynroute.Candidate(["E0", "E5", "E9"], 60.0),
...     dynroute.Candidate(["E0", "E7", "E9"], 75.0)], avoid=["E5"])
>>> policy = dynroute.CallablePolicy(lambda d: (0, "the quickest"), "quickest")
>>> d = policy.decide(ctx)
>>> d.chosen, d.policy, d.fallbacks
(1, 'rules', ['python: illegal: path1 breaks the preferences (forbidden or mandatory edges) while another does not'])
>>> policy.stats["fallbacks"]["illegal"]
1
)doc")
      .def(py::init<py::object, std::string>(), py::arg("callable"), py::arg("name"))
      .def("decide", &PythonPolicy::decide, py::arg("context"), "The Decision for a context.")
      .def_property_readonly("stats", &python_policy_stats,
                             "Decisions, those the callable made, and fallbacks by cause.");
}

}  // namespace

void bind_decision(py::module_& m) {
  bind_candidate(m);
  bind_context_parts(m);
  bind_context(m);
  bind_policy_input(m);
  bind_decision_result(m);
  bind_policies(m);
}

}  // namespace dynroute::python
