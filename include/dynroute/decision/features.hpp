// From routes in the turn graph to decision candidates: every feature a policy looks at.
//
// Contract
//   make_candidate(net, tg, model, markov, nodes, prefs, options): a route given as turn-graph
//   nodes (its SUMO edges, the vehicle's current edge first) becomes a Candidate. The vehicle
//   leaves its current edge options.start_offset seconds after the end of the latest interval the
//   Markov model observed.
//     nodes, edges   the route, as turn-graph nodes and as SUMO edge ids;
//     expected_time  junction times, signal waits (the model's expected waits, or
//                    options.signal_waits where given) and turn queues (TravelTimeModel::
//                    turn_queue) of the turns, plus the Markov prediction of
//                    each later edge at the time the vehicle reaches it (MarkovEdgeStates::
//                    predict_path, whose arrival clock counts those junction times and waits);
//                    without a Markov model, the TravelTimeModel's current times;
//     variance       the Markov prediction's (0 without one);
//     time_samples   options.samples draws of that time from the Markov model (MarkovEdgeStates::
//                    predict_path, common random numbers: candidates built with the same
//                    options.seed share the draws of their shared edges; give each decision its
//                    own seed); none without a Markov model;
//     static_cost    free-flow time of the turns (for the Bayesian prior);
//     length, traffic_lights (signalised turns), forbidden_hit and mandatory_covered (by edge id,
//     in route order).
//   Checked (InvalidArgument): an empty route; consecutive nodes without a turn arc between them.
//   Complexity: O(route length * out-degree) plus the Markov predictions.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dynroute/decision/context.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute::decision {

// Draws per candidate (docs/design-notes.md says how the count was chosen).
inline constexpr std::size_t default_time_samples = 64;

struct CandidateOptions {
  double start_offset = 0;  // s after the latest observed interval's end (see the contract)
  std::size_t samples = default_time_samples;
  std::uint64_t seed = 0;  // of the draws; the same for every candidate of one decision
  // The signal wait of each turn of the route (nodes.size() - 1 of them), replacing the model's
  // expected wait: e.g. the wait at the vehicle's predicted arrival under the signal's own plan.
  std::span<const double> signal_waits = {};
};

inline Candidate make_candidate(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                const traffic::TravelTimeModel& model,
                                const traffic::MarkovEdgeStates* markov,
                                const std::vector<NodeId>& nodes, const Preferences& prefs,
                                const CandidateOptions& options = {}) {
  if (nodes.empty()) throw InvalidArgument("make_candidate: the route has no edges");
  if (!options.signal_waits.empty() && options.signal_waits.size() + 1 != nodes.size()) {
    throw InvalidArgument("make_candidate: " + std::to_string(options.signal_waits.size()) +
                          " signal waits for a route of " + std::to_string(nodes.size()) +
                          " edges (need one per turn)");
  }
  Candidate c;
  c.nodes = nodes;
  c.edges = tg.route(net, nodes);
  const std::span<const NodeId> later(nodes.begin() + 1, nodes.end());
  std::vector<double> delays;  // junction time and signal wait before each later edge
  delays.reserve(later.size());
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const ArcId turn = tg.turn(nodes[i], nodes[i + 1]);
    if (!turn.valid()) {
      throw InvalidArgument("make_candidate: no turn from edge '" + c.edges[i] + "' to edge '" +
                            c.edges[i + 1] + "'");
    }
    const road::Connection& conn = net.connections[tg.connection[turn]];
    const double wait =
        options.signal_waits.empty() ? model.signal_wait(turn) : options.signal_waits[i];
    delays.push_back(conn.via_time + wait + model.turn_queue(turn));
    c.static_cost +=
        conn.via_time + model.free_flow_edge_time(nodes[i + 1]) + model.static_signal_wait(turn);
    c.length += conn.via_length + model.length(nodes[i + 1]);
    c.traffic_lights += model.signalised(turn) ? 1 : 0;
  }
  if (markov != nullptr) {
    c.time_samples.resize(options.samples);
    const auto p =
        markov->predict_path(later, delays, options.start_offset, c.time_samples, options.seed);
    c.expected_time = p.mean;
    c.variance = p.variance;
  } else {
    for (std::size_t i = 0; i < later.size(); ++i) {
      c.expected_time += delays[i] + model.edge_time(later[i]);
    }
  }
  for (const auto& e : c.edges) {
    if (std::find(prefs.avoid.begin(), prefs.avoid.end(), e) != prefs.avoid.end())
      c.forbidden_hit.push_back(e);
    if (std::find(prefs.mandatory.begin(), prefs.mandatory.end(), e) != prefs.mandatory.end()) {
      c.mandatory_covered.push_back(e);
    }
  }
  return c;
}

}  // namespace dynroute::decision
