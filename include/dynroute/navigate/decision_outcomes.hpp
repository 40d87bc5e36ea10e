// DecisionOutcomes: what became of each decision the navigator made. The realised time from the
// decision until the vehicle left its target edge is what a learning policy takes as its reward,
// and set against the chosen candidate's expected time it measures the prediction.
//
// Contract
//   expect(record): watches the decision of `record` (a DecisionRecord, numbered in the order
//   expect() sees them, from 0): its vehicle, time and destination, the chosen candidate's first
//   edge (where the vehicle decided), last edge (the target) and expected time. A vehicle
//   has one decision watched at a time: a newer one resolves the older as superseded at the newer
//   one's time.
//   seen(vehicle, edge, time): where a vehicle is after a step (edge invalid: inside a junction,
//   teleporting); vehicles not watched are ignored. The first time it is off its decision edge
//   sets left_at; once it has been on the target, the first time it is anywhere else resolves the
//   decision as reached (the vehicle left the target at most one step earlier).
//   arrived(vehicle, time): reached if it was last seen on the target or the target is its
//   destination (an edge shorter than a step's drive may hold it for no step), else arrived.
//   vanished(vehicle, time): vanished (teleported away, removed). end_step(time), for a caller
//   whose seen() calls name every vehicle the simulator runs (SUMO's adapter does): a watched
//   vehicle not seen since the last end_step() has left the simulation unannounced (e.g. removed
//   by TraCI, which SUMO does not list as arrived): vanished. finish(time): every decision still
//   watched resolves as unfinished. Several at once resolve in decision order.
//   take(): the outcomes resolved since the last take(), in the order they resolved.
//   summary(): counts by status over every outcome resolved so far, and for the reached ones
//   that left their decision edge, realised minus expected time (travel_s() - expected_s).
//   Times are the caller's clock (the simulator's seconds); nothing is checked but the clock
//   (InvalidArgument if a time runs backwards).
//   Complexity: one hash lookup per call; memory O(watched vehicles + outcomes not taken).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/navigate/options.hpp"

namespace dynroute::navigate {

enum class OutcomeStatus : unsigned char {
  reached,     // it left the target edge (or arrived on it)
  superseded,  // a newer decision for the vehicle came first
  arrived,     // it arrived without passing the target (its route changed)
  vanished,    // it left the simulation otherwise (teleport, removal)
  unfinished,  // the run ended first
};
inline constexpr std::size_t outcome_status_count = 5;
inline constexpr const char* status_name(OutcomeStatus s) noexcept {
  switch (s) {
    case OutcomeStatus::reached:
      return "reached";
    case OutcomeStatus::superseded:
      return "superseded";
    case OutcomeStatus::arrived:
      return "arrived";
    case OutcomeStatus::vanished:
      return "vanished";
    case OutcomeStatus::unfinished:
      return "unfinished";
  }
  return "?";
}

struct DecisionOutcome {
  std::string vehicle;
  std::uint64_t decision = 0;  // its number in expect() order (the line of decisions.jsonl)
  NodeId target;
  bool applied = false;           // the simulator took the chosen route
  double decided_at = 0;          // s
  double left_at = std::nan("");  // s, when it was first seen off its decision edge (NaN: never)
  double resolved_at = 0;         // s
  double expected_s = 0;          // the chosen candidate's expected time (from leaving its edge)
  OutcomeStatus status = OutcomeStatus::unfinished;
  // s from the decision until it resolved: for `reached`, the time to leave the target.
  double realised_s() const noexcept { return resolved_at - decided_at; }
  // s from leaving the decision edge until it resolved (NaN if it never left): what expected_s
  // predicts, for `reached`.
  double travel_s() const noexcept { return resolved_at - left_at; }
};

struct OutcomeSummary {
  std::array<std::size_t, outcome_status_count> by_status{};
  std::vector<double> errors_s;  // reached: travel_s() - expected_s, in the order they resolved
};

class DecisionOutcomes {
 public:
  void expect(const DecisionRecord& record);
  void seen(const std::string& vehicle, NodeId edge, double time);
  void arrived(const std::string& vehicle, double time);
  void vanished(const std::string& vehicle, double time) {
    resolve(vehicle, time, OutcomeStatus::vanished);
  }
  void end_step(double time);
  void finish(double time);
  std::vector<DecisionOutcome> take() { return std::exchange(resolved_, {}); }
  const OutcomeSummary& summary() const noexcept { return summary_; }
  std::size_t watched() const noexcept { return watched_.size(); }

 private:
  struct Watched {
    DecisionOutcome outcome;
    NodeId from;
    NodeId destination;
    std::uint64_t seen_in = 0;  // the step (end_step count) it was last seen or decided in
    bool on_target = false, been_on_target = false;
  };
  void tick(double time);
  template <class Pred>
  void close_all(const Pred& pred, double time, OutcomeStatus status);
  void resolve(const std::string& vehicle, double time, OutcomeStatus status);
  void close(Watched& w, double time, OutcomeStatus status);

  std::unordered_map<std::string, Watched> watched_;
  std::vector<DecisionOutcome> resolved_;
  OutcomeSummary summary_;
  std::uint64_t next_number_ = 0, step_ = 0;
  double clock_ = -INFINITY;
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline void DecisionOutcomes::tick(double time) {
  if (time < clock_) {
    throw InvalidArgument("DecisionOutcomes: time " + dynroute::detail::number_to_string(time) +
                          " s runs back from " + dynroute::detail::number_to_string(clock_) + " s");
  }
  clock_ = time;
}

inline void DecisionOutcomes::expect(const DecisionRecord& record) {
  tick(record.time);
  resolve(record.vehicle, record.time, OutcomeStatus::superseded);
  const decision::Candidate& chosen = record.context.candidates.at(record.decision.chosen);
  Watched w;
  w.outcome.vehicle = record.vehicle;
  w.outcome.decision = next_number_++;
  w.outcome.target = chosen.nodes.empty() ? NodeId::invalid() : chosen.nodes.back();
  w.outcome.applied = record.applied;
  w.outcome.decided_at = record.time;
  w.outcome.expected_s = chosen.expected_time;
  w.from = chosen.nodes.empty() ? NodeId::invalid() : chosen.nodes.front();
  w.destination = record.destination;
  w.seen_in = step_;
  watched_.insert_or_assign(record.vehicle, std::move(w));
}

inline void DecisionOutcomes::seen(const std::string& vehicle, NodeId edge, double time) {
  tick(time);
  const auto it = watched_.find(vehicle);
  if (it == watched_.end()) return;
  Watched& w = it->second;
  w.seen_in = step_;
  if (std::isnan(w.outcome.left_at) && edge != w.from) w.outcome.left_at = time;
  w.on_target = edge.valid() && edge == w.outcome.target;
  if (w.on_target) {
    w.been_on_target = true;
  } else if (w.been_on_target) {
    close(w, time, OutcomeStatus::reached);
    watched_.erase(it);
  }
}

inline void DecisionOutcomes::arrived(const std::string& vehicle, double time) {
  const auto it = watched_.find(vehicle);
  if (it == watched_.end()) return tick(time);
  const Watched& w = it->second;
  const bool reached = w.on_target || w.outcome.target == w.destination;
  resolve(vehicle, time, reached ? OutcomeStatus::reached : OutcomeStatus::arrived);
}

template <class Pred>
void DecisionOutcomes::close_all(const Pred& pred, double time, OutcomeStatus status) {
  tick(time);
  std::vector<std::unordered_map<std::string, Watched>::iterator> closing;
  for (auto it = watched_.begin(); it != watched_.end(); ++it) {
    if (pred(it->second)) closing.push_back(it);
  }
  std::sort(closing.begin(), closing.end(), [](const auto& a, const auto& b) {
    return a->second.outcome.decision < b->second.outcome.decision;  // not the hash map's order
  });
  for (const auto& it : closing) {
    close(it->second, time, status);
    watched_.erase(it);
  }
}

inline void DecisionOutcomes::end_step(double time) {
  close_all([this](const Watched& w) { return w.seen_in != step_; }, time, OutcomeStatus::vanished);
  ++step_;
}

inline void DecisionOutcomes::finish(double time) {
  close_all([](const Watched&) { return true; }, time, OutcomeStatus::unfinished);
}

inline void DecisionOutcomes::resolve(const std::string& vehicle, double time,
                                      OutcomeStatus status) {
  tick(time);
  const auto it = watched_.find(vehicle);
  if (it == watched_.end()) return;
  close(it->second, time, status);
  watched_.erase(it);
}

inline void DecisionOutcomes::close(Watched& w, double time, OutcomeStatus status) {
  DecisionOutcome& o = w.outcome;
  o.resolved_at = time;
  o.status = status;
  // A vehicle that arrives on its decision edge's successor within a step never shows off it.
  if (std::isnan(o.left_at) && status == OutcomeStatus::reached) o.left_at = time;
  ++summary_.by_status[static_cast<std::size_t>(status)];
  if (status == OutcomeStatus::reached) summary_.errors_s.push_back(o.travel_s() - o.expected_s);
  resolved_.push_back(std::move(o));
}

}  // namespace dynroute::navigate
