// What a Python policy is given: dynroute.PolicyInput and the decision layer's plain data
// (Candidate, Junction, Preferences, CriterionRanking), read-only copies.
#include <pybind11/stl.h>

#include <string>

#include "graph.hpp"
#include "python_policy.hpp"

namespace dynroute::python {
namespace {

py::array_t<double> to_numpy(const std::vector<double>& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

void bind_candidate(py::module_& m) {
  using decision::Candidate;
  py::class_<Candidate>(m, "Candidate", R"doc(
One candidate route of a decision, with every feature a policy may use (see PolicyInput).

>>> c = dynroute.Candidate()
>>> c.expected_time, c.edges
(0.0, [])
)doc")
      .def(py::init<>())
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
>>> dynroute.PolicyInput().candidates
[]
)doc")
      .def(py::init<>())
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
      .def("__repr__", [](const PolicyInput& in) {
        return "<dynroute.PolicyInput: vehicle '" + in.context.vehicle + "' at " +
               std::to_string(in.context.time) + " s, " +
               std::to_string(in.context.candidates.size()) + " candidates>";
      });
}

}  // namespace

void bind_decision(py::module_& m) {
  bind_candidate(m);
  bind_context_parts(m);
  bind_policy_input(m);
}

}  // namespace dynroute::python
