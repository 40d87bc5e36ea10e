// Is the Bayesian posterior calibrated? Replays a recorded SUMO edgeData series: at each interval
// (after a warm-up), vehicles at random origin edges choose among k alternatives to random
// destinations; each candidate gets the Markov prediction (arrival-time aware) and the
// BayesianScorer's posterior; the truth is the candidate's travel time driven through the recorded
// series (each edge's measured time in the interval the vehicle reaches it, free flow where the
// edge was empty, plus junction times and expected signal waits). Shared by dynroute-predict
// --calibration and the tests.
//
//   Brier score: mean over decisions of sum_c (p_c - [c was fastest])^2, for the posterior, the
//   uniform posterior 1/n, and the 0/1 argmin of the expected times.
//   Reliability: decisions binned by the chosen (largest) posterior, against the share in which
//   the chosen candidate really was fastest.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "dynroute/decision/bayes.hpp"
#include "dynroute/decision/features.hpp"
#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/search/random_pairs.hpp"
#include "predict/replay.hpp"

namespace dynroute_predict {

struct CalibrationOptions {
  std::size_t decisions_per_interval = 20;
  std::size_t warmup_intervals = 10;  // the Markov model learns before decisions are scored
  std::size_t k = 3;
  double theta = 0.5;  // alternatives' maximum similarity
  std::uint64_t seed = 1;
  traffic::MarkovOptions markov;  // its interval is set to the series' period
  decision::BayesOptions bayes;
};

struct ReliabilityBin {
  double low = 0, high = 0;  // posterior range [low, high)
  std::size_t decisions = 0;
  double mean_posterior = 0;
  double share_fastest = 0;
};

struct CalibrationResult {
  std::size_t decisions = 0;
  double brier_posterior = 0, brier_uniform = 0, brier_argmin = 0;
  std::vector<ReliabilityBin> bins;  // 0.1 wide
};

namespace detail {

// The recorded series as a lookup: measured time of (interval, node), or -1 where empty.
class RecordedTimes {
 public:
  RecordedTimes(const road::TurnGraph& tg, const io::EdgeDataSeries& series)
      : nodes_(tg.graph.num_nodes()),
        begin_(series.intervals.front().begin),
        period_(series_period(series)),
        times_(series.intervals.size() * nodes_, -1.0) {
    const IntervalMeasurements data = measurements(tg, series);
    for (std::size_t i = 0; i < data.size(); ++i) {
      for (const Measurement& m : data[i]) times_[i * nodes_ + m.node.index()] = m.travel_time;
    }
  }
  std::size_t intervals() const noexcept { return times_.size() / nodes_; }
  double end_of(std::size_t interval) const {
    return begin_ + period_ * static_cast<double>(interval + 1);
  }
  double period() const noexcept { return period_; }
  // The measured time of node v in the interval holding time t; -1 if empty or past the end.
  bool lookup(double t, NodeId v, double& seconds) const {
    const double q = std::floor((t - begin_) / period_);
    if (q < 0 || q >= static_cast<double>(intervals())) return false;
    seconds = times_[static_cast<std::size_t>(q) * nodes_ + v.index()];
    return true;
  }

 private:
  std::size_t nodes_;
  double begin_, period_;
  std::vector<double> times_;
};

// The candidate's travel time driven through the recording from time `now`; false if the drive
// runs past the recording's end.
inline bool realised_time(const road::RoadNetwork& net, const road::TurnGraph& tg,
                          const traffic::TravelTimeModel& free_flow, const RecordedTimes& recorded,
                          std::span<const NodeId> route, double now, double& seconds) {
  double t = now;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    for (ArcId a : tg.graph.out_arcs(route[i])) {
      if (tg.graph.head(a) != route[i + 1]) continue;
      t += net.connections[tg.connection[a]].via_time + free_flow.static_signal_wait(a);
      break;
    }
    double measured = -1;
    if (!recorded.lookup(t, route[i + 1], measured)) return false;
    t += measured > 0 ? measured : free_flow.free_flow_edge_time(route[i + 1]);
  }
  seconds = t - now;
  return true;
}

inline double brier(const std::vector<double>& p, std::size_t fastest) {
  double sum = 0;
  for (std::size_t c = 0; c < p.size(); ++c) {
    const double hit = c == fastest ? 1.0 : 0.0;
    sum += (p[c] - hit) * (p[c] - hit);
  }
  return sum;
}

// Scores one decision into `result`; false if it could not be scored (drive past the end).
struct DecisionOutcome {
  std::vector<double> posterior, argmin;
  std::size_t fastest = 0;
};

}  // namespace detail

inline CalibrationResult calibrate(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                   const io::EdgeDataSeries& series,
                                   const CalibrationOptions& options) {
  traffic::MarkovOptions markov_options = options.markov;
  markov_options.interval = series_period(series);
  traffic::MarkovEdgeStates markov(traffic::free_flow_times(net, tg),
                                   traffic::edge_classes(net, tg), markov_options);
  const traffic::TravelTimeModel free_flow(net, tg);
  const detail::RecordedTimes recorded(tg, series);
  const IntervalMeasurements data = measurements(tg, series);
  const decision::BayesianScorer scorer(options.bayes);
  AlternativesQuery<StaticDigraph, double> alternatives(tg.graph);
  AlternativesOptions alt;
  alt.k = options.k;
  alt.theta = options.theta;

  CalibrationResult result;
  std::vector<std::size_t> bin_count(10, 0);
  std::vector<double> bin_posterior(10, 0), bin_hits(10, 0);
  std::vector<double> measured(tg.graph.num_nodes()), entered(tg.graph.num_nodes());
  for (std::size_t i = 0; i < data.size(); ++i) {
    std::fill(measured.begin(), measured.end(), -1.0);
    std::fill(entered.begin(), entered.end(), 0.0);
    for (const Measurement& m : data[i]) {
      measured[m.node.index()] = m.travel_time;
      entered[m.node.index()] = m.entered;
    }
    for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
      markov.observe(NodeId(v), {-1, measured[v] > 0 ? -1.0 : 0.0, measured[v], entered[v]});
    }
    if (i < options.warmup_intervals) continue;
    const double now = recorded.end_of(i);
    for (const auto& [s, t] : random_reachable_pairs(
             tg.graph, free_flow, options.decisions_per_interval, options.seed + i)) {
      const auto paths = alternatives.run(free_flow, free_flow, s, t, alt);
      if (paths.size() < 2) continue;  // nothing to choose
      std::vector<decision::Candidate> candidates;
      std::vector<double> truth;
      bool complete = true;
      for (std::size_t c = 0; c < paths.size() && complete; ++c) {
        const std::vector<NodeId> route(paths[c].nodes.begin(), paths[c].nodes.end());
        candidates.push_back(decision::make_candidate(net, tg, free_flow, &markov, route, {}));
        double seconds = 0;
        complete = detail::realised_time(net, tg, free_flow, recorded, route, now, seconds);
        truth.push_back(seconds);
      }
      if (!complete) continue;
      scorer.score(candidates);
      const std::size_t n = candidates.size();
      const std::size_t fastest =
          static_cast<std::size_t>(std::min_element(truth.begin(), truth.end()) - truth.begin());
      std::vector<double> posterior(n), uniform(n, 1.0 / static_cast<double>(n)), argmin(n, 0.0);
      std::size_t chosen = 0, quickest = 0;
      for (std::size_t c = 0; c < n; ++c) {
        posterior[c] = candidates[c].posterior;
        if (posterior[c] > posterior[chosen]) chosen = c;
        if (candidates[c].expected_time < candidates[quickest].expected_time) quickest = c;
      }
      argmin[quickest] = 1.0;
      result.brier_posterior += detail::brier(posterior, fastest);
      result.brier_uniform += detail::brier(uniform, fastest);
      result.brier_argmin += detail::brier(argmin, fastest);
      const std::size_t bin =
          std::min<std::size_t>(9, static_cast<std::size_t>(posterior[chosen] * 10));
      ++bin_count[bin];
      bin_posterior[bin] += posterior[chosen];
      bin_hits[bin] += chosen == fastest ? 1.0 : 0.0;
      ++result.decisions;
    }
  }
  if (result.decisions > 0) {
    const double d = static_cast<double>(result.decisions);
    result.brier_posterior /= d;
    result.brier_uniform /= d;
    result.brier_argmin /= d;
  }
  for (std::size_t b = 0; b < 10; ++b) {
    if (bin_count[b] == 0) continue;
    const double count = static_cast<double>(bin_count[b]);
    result.bins.push_back({0.1 * static_cast<double>(b), 0.1 * static_cast<double>(b + 1),
                           bin_count[b], bin_posterior[b] / count, bin_hits[b] / count});
  }
  return result;
}

}  // namespace dynroute_predict
