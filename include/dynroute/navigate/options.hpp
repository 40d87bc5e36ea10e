// What the navigator is told and what it reports: its options, a vehicle's preferences, the
// record handed to the decision sink, a vehicle it released, and its counters.
//
// Contract
//   check(options) throws InvalidArgument unless k >= 2, decision_distance >= 0, interval > 0,
//   signal_arrival_spread finite and in [0, 1],
//   threads >= 1, horizon >= 0, max_speed_factor is finite and >= 0, hold_gain is finite and
//   >= 0, hold_share in [0, 1], saturation and keep_turn_occupancy finite and >= 0 (the
//   coordination options are checked by the OccupancyLedger). loops_from_name(name) throws
//   InvalidArgument for a name not in loops_names. Nothing else here computes.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/decision/context.hpp"
#include "dynroute/decision/features.hpp"
#include "dynroute/navigate/coordination.hpp"

namespace dynroute::navigate {

// Which alternatives that come back through where they have been are offered (each rule applies
// while at least one alternative passes it; the plan's own way is never left out for it).
enum class Loops : unsigned char {
  allowed,              // every loopless path of the turn graph
  no_yielding_u_turns,  // none with a turnaround that yields to other streams (no signal)
  no_u_turns,           // none with a turnaround (a SUMO connection with dir="t")
  no_revisits           // none that passes a junction twice (a U-turn, or around a block)
};

inline constexpr std::array<const char*, 4> loops_names = {"allowed", "no-yielding-u-turns",
                                                           "no-u-turns", "no-revisits"};
inline constexpr const char* loops_name(Loops rule) noexcept {
  return loops_names[static_cast<std::size_t>(rule)];
}
// The rule of a name in loops_names; InvalidArgument naming it otherwise.
inline Loops loops_from_name(std::string_view name) {
  for (std::size_t i = 0; i < loops_names.size(); ++i) {
    if (name == loops_names[i]) return static_cast<Loops>(i);
  }
  throw InvalidArgument("unknown loop rule '" + std::string(name) +
                        "' (allowed, no-yielding-u-turns, no-u-turns or no-revisits)");
}

struct NavigatorOptions {
  double decision_distance = 60;  // m before the end of the edge
  std::size_t k = 3;              // alternatives per decision
  double theta = 0.5;             // their largest similarity
  double interval = 30;           // s between observations (the simulator's observation period)
  std::size_t samples = decision::default_time_samples;  // draws per candidate
  double horizon = 300;  // s of free-flow driving along the plan that candidates cover (0: all)
  // Choices predicted slower than the plan a vehicle may make (a Bayesian or language-model
  // policy may have reasons); after them it is offered only candidates no slower than its plan.
  std::size_t max_detours = 3;
  // s ahead within which a signal's wait is the one its own plan gives at the predicted arrival
  // (exact for fixed-time programs); beyond, and with 0, the expected red wait.
  double signal_lookahead = 90;
  // Such a wait is the mean over arrivals within +- this share of the time ahead (five points):
  // a forecast arrival is uncertain, and a way timed to catch each green exactly is fragile.
  double signal_arrival_spread = 0.15;
  // The earliest way to the target on that timeline (a time-dependent search: each turn's wait
  // as the signal's plan gives it around the arrival the search predicts) is a candidate too,
  // beside the k alternatives of the current travel times. Measured in docs/design-notes.md.
  bool earliest_way = true;
  std::size_t threads = 1;  // for the candidates of a batch (results do not depend on it)
  // Decide again although neither the observations nor the target changed since the vehicle's
  // last decision (off: such a junction is passed undecided, counted as unchanged).
  bool redecide_unchanged = false;
  // The fastest a vehicle drives, as a multiple of its edge's speed limit (SUMO's default speed
  // factor is capped at 2). A vehicle's position is read again only when, that fast, it could
  // have reached its decision zone or its edge's end; 0 reads every position at every update.
  double max_speed_factor = 2;
  // Do no harm: a vehicle leaves its plan's way to the target only for a candidate faster than
  // that way in at least hold_share of the draws (common random numbers) and by at least
  // hold_gain s of expected time; otherwise it keeps its plan (counted as held). 0 and 0: off,
  // the policy's choice always stands.
  double hold_gain = 0;   // s
  double hold_share = 0;  // in [0, 1]
  // Spillback: a candidate that enters an edge (other than the plan's own way) filled to at least
  // this share of its storage (traffic::StorageModel, the latest observation) is not offered;
  // 0: off.
  double saturation = 0;
  // Which looping alternatives are left out: by default the turnarounds without a signal, whose
  // wait for a gap in every other stream the travel-time model does not see (measured in
  // docs/design-notes.md).
  Loops loops = Loops::no_yielding_u_turns;
  // A vehicle on its plan, on an edge filled to at least this share of its storage
  // (traffic::StorageModel, the latest observation), changes no lanes: it is offered its plan's
  // turn out of the edge and the turns its lane leads into, no other (a lane change within a
  // queue SUMO's vehicles often cannot make: they stand at the lane's end until teleported for
  // the wrong lane). Needs the vehicle's lane (VehiclePosition::lane); 0: off. Measured in
  // docs/design-notes.md.
  double keep_turn_occupancy = 0.5;
  CoordinationOptions coordination;
};

struct VehiclePreferences {
  std::vector<NodeId> mandatory;  // in order
  std::vector<NodeId> avoid;
};

// What the sink receives for every decision.
struct DecisionRecord {
  const std::string& vehicle;
  double time;
  const decision::DecisionContext& context;
  const decision::Decision& decision;
  bool applied;  // the simulator took the route
  // The decision's own time, us: its candidates (search, prediction, features) in phase a, then
  // its load delays, the policy, the splice and set_route in phase b; not the sink's.
  double latency_us;
  NodeId destination;  // the vehicle's (the last edge of its route)
};

// Why the navigator released a vehicle from control before it arrived.
enum class ReleaseCause : unsigned char {
  unroutable,    // no route to its destination (or target) through its preferences
  inconsistent,  // what the simulator reports of it disagreed with itself, twice in a row
  simulator,     // the simulator failed to report it (a dynroute::Error, e.g. an unknown edge)
};
inline constexpr std::size_t release_cause_count = 3;
inline constexpr const char* cause_name(ReleaseCause c) noexcept {
  switch (c) {
    case ReleaseCause::unroutable:
      return "unroutable";
    case ReleaseCause::inconsistent:
      return "inconsistent";
    case ReleaseCause::simulator:
      return "simulator";
  }
  return "?";
}

// A vehicle the navigator could not serve, and why (it was released from control and keeps the
// route it had).
struct VehicleError {
  std::string vehicle;
  double time = 0;
  std::string message;
  ReleaseCause cause = ReleaseCause::unroutable;
  std::vector<std::string> edges;  // the edges involved (e.g. where it is, where it was expected)
};

// Candidates a decision did not offer, by reason.
struct CandidatesLeftOut {
  std::size_t saturated = 0;  // they entered a saturated edge off the plan (options.saturation)
  std::size_t looping = 0;    // they came back through where they were (options.loops)
  std::size_t turning = 0;    // they left a queued edge by another turn (keep_turn_occupancy)
  CandidatesLeftOut& operator+=(const CandidatesLeftOut& o) noexcept {
    saturated += o.saturated;
    looping += o.looping;
    turning += o.turning;
    return *this;
  }
};

struct NavigatorStats {
  std::size_t controlled = 0, planned = 0, unroutable = 0, decisions = 0, applied = 0, refused = 0,
              single_route = 0, vanished = 0, arrived = 0, batches = 0, detours = 0;
  std::size_t one_way_on = 0;  // junctions passed undecided: one way on
  std::size_t unchanged = 0;   // junctions passed undecided: no new observation, same target
  std::array<std::size_t, release_cause_count> released{};  // by ReleaseCause (unroutable too)
  std::size_t held = 0;          // decisions whose choice did not beat the plan enough (hold_*)
  std::size_t search_nodes = 0;  // nodes the decision points' alternatives searches touched
  CandidatesLeftOut left_out;
};

inline void check(const NavigatorOptions& o) {
  if (!(o.hold_gain >= 0) || !std::isfinite(o.hold_gain) || !(o.hold_share >= 0) ||
      !(o.hold_share <= 1) || !(o.saturation >= 0) || !std::isfinite(o.saturation)) {
    throw InvalidArgument(
        "Navigator: need a finite hold_gain >= 0 (got " +
        dynroute::detail::number_to_string(o.hold_gain) + " s) and hold_share in [0, 1] (got " +
        dynroute::detail::number_to_string(o.hold_share) + ") and a finite saturation >= 0 (got " +
        dynroute::detail::number_to_string(o.saturation) + ")");
  }
  if (!(o.keep_turn_occupancy >= 0) || !std::isfinite(o.keep_turn_occupancy)) {
    throw InvalidArgument("Navigator: need a finite keep_turn_occupancy >= 0 (got " +
                          dynroute::detail::number_to_string(o.keep_turn_occupancy) + ")");
  }
  if (!(o.signal_arrival_spread >= 0) || !(o.signal_arrival_spread <= 1)) {
    throw InvalidArgument("Navigator: need signal_arrival_spread in [0, 1] (got " +
                          dynroute::detail::number_to_string(o.signal_arrival_spread) + ")");
  }
  if (o.k < 2 || !(o.decision_distance >= 0) || !(o.interval > 0) || o.threads < 1 ||
      !(o.horizon >= 0) || !(o.max_speed_factor >= 0) || std::isinf(o.max_speed_factor)) {
    throw InvalidArgument("Navigator: need k >= 2 (got " + std::to_string(o.k) +
                          "), threads >= 1 (got " + std::to_string(o.threads) +
                          "), decision_distance >= 0, interval > 0, horizon >= 0 and a finite "
                          "max_speed_factor >= 0 (got " +
                          dynroute::detail::number_to_string(o.max_speed_factor) + ")");
  }
}

}  // namespace dynroute::navigate
