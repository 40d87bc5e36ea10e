// Coordinator: what the navigator does about the other vehicles it routes. The base class does
// nothing (coordination off); LedgerCoordinator books every route set in an OccupancyLedger
// (navigate/coordination.hpp) and charges each later decision the delay those bookings add.
//
// Contract
//   make_coordinator(net, tg, options, timing) gives a LedgerCoordinator when options.enabled,
//   else a Coordinator; both build and check the same ledger (so bad options throw either way),
//   and ledger() is empty while nothing is booked. A LedgerCoordinator:
//     observe(edge, obs, interval)  the ledger's background flow on the edge: obs.entered less
//                                   the booked entries the ledger noted since the last
//                                   observation, over the interval (unknown counts leave it as
//                                   it was; the noted entries are forgotten either way);
//     snapshot(now, delay)          delay[v] = the ledger's peak delay on v over
//                                   [now, now + lookahead]: the alternatives searches' extra
//                                   metric for a batch;
//     book(b, route, start)         replaces b (dropped if held) with route's entries, timed from
//                                   `start` by the RouteTiming, and holds it;
//     pass(b, edge)                 the ledger forgets the entries the vehicle has left behind;
//     withdraw(b) / restore(b)      drops b if held / holds b if not: a vehicle's own booking
//                                   leaves the ledger while it decides and comes back if its
//                                   route stays (one path, a refused route, a policy that threw);
//     add_load_delays(cands, entries)
//                                   each candidate's coordination_delay = the sum over its later
//                                   edges of the ledger's delay at the candidate's predicted
//                                   entry (entries[i][e]), added to its expected time and to every
//                                   draw.
//   The base class's members do nothing.
//   Complexity: as the ledger's operations; snapshot O(nodes * buckets held per node).
#pragma once

#include <algorithm>
#include <memory>
#include <span>
#include <vector>

#include "dynroute/core/ids.hpp"
#include "dynroute/decision/context.hpp"
#include "dynroute/navigate/coordination.hpp"
#include "dynroute/navigate/route_timing.hpp"
#include "dynroute/traffic/capacity.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/observation.hpp"

namespace dynroute::navigate {

class Coordinator {
 public:
  Coordinator(const road::RoadNetwork& net, const road::TurnGraph& tg,
              const CoordinationOptions& options)
      : ledger_(traffic::discharge_capacities(net, tg, options.discharge), options) {}
  virtual ~Coordinator() = default;
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  const OccupancyLedger& ledger() const noexcept { return ledger_; }

  virtual void observe(NodeId, const traffic::EdgeObservation&, double) {}
  virtual void snapshot(double, NodeArray<double>&) const {}
  virtual void book(Booking&, std::span<const NodeId>, double) {}
  virtual void pass(Booking&, NodeId) {}
  virtual void withdraw(Booking&) {}
  virtual void restore(Booking&) {}
  virtual void add_load_delays(std::vector<decision::Candidate>&,
                               const std::vector<std::vector<double>>&) const {}

 protected:
  OccupancyLedger ledger_;
};

class LedgerCoordinator final : public Coordinator {
 public:
  LedgerCoordinator(const road::RoadNetwork& net, const road::TurnGraph& tg,
                    const CoordinationOptions& options, const RouteTiming& timing)
      : Coordinator(net, tg, options), timing_(&timing) {}

  void observe(NodeId edge, const traffic::EdgeObservation& obs, double interval) override {
    const double booked = ledger_.take_entries(edge);
    if (obs.entered >= 0)
      ledger_.set_background(edge, std::max(0.0, obs.entered - booked) / interval);
  }
  void snapshot(double now, NodeArray<double>& delay) const override {
    const double until = now + ledger_.options().lookahead;
    for (std::uint32_t v = 0; v < delay.size(); ++v) {
      delay[NodeId(v)] = ledger_.peak_delay(NodeId(v), now, until);
    }
  }
  void book(Booking& b, std::span<const NodeId> route, double start) override {
    withdraw(b);
    b = ledger_.book(route, timing_->timeline(route, start).entries);
    ledger_.hold(b);
  }
  void pass(Booking& b, NodeId edge) override { ledger_.pass(b, edge); }
  void withdraw(Booking& b) override {
    if (b.held) ledger_.drop(b);
  }
  void restore(Booking& b) override {
    if (!b.held) ledger_.hold(b);
  }
  void add_load_delays(std::vector<decision::Candidate>& candidates,
                       const std::vector<std::vector<double>>& entries) const override;

 private:
  const RouteTiming* timing_;
};

inline void LedgerCoordinator::add_load_delays(
    std::vector<decision::Candidate>& candidates,
    const std::vector<std::vector<double>>& entries) const {
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    decision::Candidate& c = candidates[i];
    double delay = 0;
    for (std::size_t e = 0; e + 1 < c.nodes.size(); ++e) {
      delay += ledger_.delay_at(c.nodes[e + 1], entries[i][e]);
    }
    c.coordination_delay = delay;
    c.expected_time += delay;
    for (double& draw : c.time_samples) draw += delay;
  }
}

inline std::unique_ptr<Coordinator> make_coordinator(const road::RoadNetwork& net,
                                                     const road::TurnGraph& tg,
                                                     const CoordinationOptions& options,
                                                     const RouteTiming& timing) {
  if (options.enabled) return std::make_unique<LedgerCoordinator>(net, tg, options, timing);
  return std::make_unique<Coordinator>(net, tg, options);
}

}  // namespace dynroute::navigate
