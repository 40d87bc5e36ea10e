// Is the Bayesian posterior calibrated? Replays a recorded SUMO edgeData series: at each interval
// (after a warm-up), vehicles at random origin edges choose among k alternatives to random
// destinations; each candidate gets the Markov prediction (arrival-time aware) and the
// BayesianScorer's posterior; the truth is the candidate's travel time driven through the recorded
// series (each edge's measured time in the interval the vehicle reaches it, free flow where no
// vehicle entered it then, plus junction times and expected signal waits). Shared by
// dynroute-predict
// --calibration and the tests.
//
//   Brier score: mean over decisions of sum_c (p_c - [c was fastest])^2, for the posterior, the
//   uniform posterior 1/n, and the 0/1 argmin of the expected times.
//   Reliability: decisions binned by the chosen (largest) posterior, against the share in which
//   the chosen candidate really was fastest.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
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
  std::size_t samples = decision::default_time_samples;  // per candidate; 0: the normal law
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
  // Expected calibration error: the decision-weighted mean of |mean posterior - share fastest|.
  double calibration_error = 0;
};

namespace detail {

// The recorded series as a lookup: the time measured on (interval, node) where vehicles entered,
// as in the replay's truth; -1 elsewhere (empty, or only standing vehicles).
class RecordedTimes {
 public:
  RecordedTimes(const road::TurnGraph& tg, const io::EdgeDataSeries& series)
      : nodes_(tg.graph.num_nodes()),
        begin_(series.intervals.front().begin),
        period_(series_period(series)),
        times_(series.intervals.size() * nodes_, -1.0) {
    const IntervalMeasurements data = measurements(tg, series);
    for (std::size_t i = 0; i < data.size(); ++i) {
      for (const Measurement& m : data[i]) {
        if (m.entered > 0) times_[i * nodes_ + m.node.index()] = m.travel_time;
      }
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
    const ArcId a = tg.turn(route[i], route[i + 1]);  // candidates are paths: it exists
    if (a.valid())
      t += net.connections[tg.connection[a]].via_time + free_flow.static_signal_wait(a);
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

// One decision: its candidates (scored) and the realised time of each.
struct ScoredDecision {
  std::vector<decision::Candidate> candidates;
  std::vector<decision::CandidateScore> scores;  // by candidate
  std::vector<double> realised;
};

// The Brier sums and the reliability bins, decision by decision.
class CalibrationTally {
 public:
  void add(const ScoredDecision& d) {
    const auto& cs = d.candidates;
    const std::size_t n = cs.size();
    const std::size_t fastest = static_cast<std::size_t>(
        std::min_element(d.realised.begin(), d.realised.end()) - d.realised.begin());
    std::vector<double> posterior(n), uniform(n, 1.0 / static_cast<double>(n)), argmin(n, 0.0);
    std::size_t chosen = 0, quickest = 0;
    for (std::size_t c = 0; c < n; ++c) {
      posterior[c] = d.scores[c].posterior;
      if (posterior[c] > posterior[chosen]) chosen = c;
      if (cs[c].expected_time < cs[quickest].expected_time) quickest = c;
    }
    argmin[quickest] = 1.0;
    out_.brier_posterior += brier(posterior, fastest);
    out_.brier_uniform += brier(uniform, fastest);
    out_.brier_argmin += brier(argmin, fastest);
    const std::size_t bin =
        std::min<std::size_t>(9, static_cast<std::size_t>(posterior[chosen] * 10));
    ++count_[bin];
    posterior_sum_[bin] += posterior[chosen];
    hits_[bin] += chosen == fastest ? 1.0 : 0.0;
    ++out_.decisions;
  }
  CalibrationResult result() const {
    CalibrationResult r = out_;
    if (r.decisions > 0) {
      const double d = static_cast<double>(r.decisions);
      r.brier_posterior /= d;
      r.brier_uniform /= d;
      r.brier_argmin /= d;
    }
    for (std::size_t b = 0; b < count_.size(); ++b) {
      if (count_[b] == 0) continue;
      const double n = static_cast<double>(count_[b]);
      r.bins.push_back({0.1 * static_cast<double>(b), 0.1 * static_cast<double>(b + 1), count_[b],
                        posterior_sum_[b] / n, hits_[b] / n});
      r.calibration_error +=
          std::abs(posterior_sum_[b] - hits_[b]) / static_cast<double>(r.decisions);
    }
    return r;
  }

 private:
  CalibrationResult out_;
  std::array<std::size_t, 10> count_{};
  std::array<double, 10> posterior_sum_{}, hits_{};
};

// Candidates from s to t on free flow, predicted and scored, with their realised times; nothing if
// there is a single candidate or a drive runs past the recording.
class DecisionMaker {
 public:
  DecisionMaker(const road::RoadNetwork& net, const road::TurnGraph& tg,
                const RecordedTimes& recorded, const CalibrationOptions& options)
      : net_(net),
        tg_(tg),
        recorded_(recorded),
        free_flow_(net, tg),
        scorer_(options.bayes),
        alternatives_(tg.graph),
        samples_(options.samples) {
    options_.k = options.k;
    options_.theta = options.theta;
  }
  const traffic::TravelTimeModel& free_flow() const noexcept { return free_flow_; }

  std::optional<ScoredDecision> decide(const traffic::MarkovEdgeStates& markov, NodeId s, NodeId t,
                                       double now) {
    const auto paths = alternatives_.run(free_flow_, free_flow_, s, t, options_);
    if (paths.size() < 2) return std::nullopt;
    const decision::CandidateOptions candidate{0, samples_, ++decisions_};
    ScoredDecision d;
    for (std::size_t c = 0; c < paths.size(); ++c) {
      const std::vector<NodeId> route(paths[c].nodes.begin(), paths[c].nodes.end());
      double seconds = 0;
      if (!realised_time(net_, tg_, free_flow_, recorded_, route, now, seconds)) {
        return std::nullopt;
      }
      d.candidates.push_back(
          decision::make_candidate(net_, tg_, free_flow_, &markov, route, {}, candidate));
      d.realised.push_back(seconds);
    }
    d.scores = scorer_.score(d.candidates);
    return d;
  }

 private:
  const road::RoadNetwork& net_;
  const road::TurnGraph& tg_;
  const RecordedTimes& recorded_;
  traffic::TravelTimeModel free_flow_;
  decision::BayesianScorer scorer_;
  AlternativesQuery<StaticDigraph, double> alternatives_;
  AlternativesOptions options_;
  std::size_t samples_;
  std::uint64_t decisions_ = 0;  // the draws' seed: each decision its own numbers
};

}  // namespace detail

inline CalibrationResult calibrate(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                   const io::EdgeDataSeries& series,
                                   const CalibrationOptions& options) {
  traffic::MarkovEdgeStates markov = replay_predictor(net, tg, series, options.markov);
  const detail::RecordedTimes recorded(tg, series);
  const IntervalMeasurements data = measurements(tg, series);
  detail::DecisionMaker maker(net, tg, recorded, options);
  detail::CalibrationTally tally;
  IntervalFeed feed(tg.graph.num_nodes());
  for (std::size_t i = 0; i < data.size(); ++i) {
    feed.load(data[i]);
    feed.feed(markov);
    if (i < options.warmup_intervals) continue;
    const auto pairs = random_reachable_pairs(tg.graph, maker.free_flow(),
                                              options.decisions_per_interval, options.seed + i);
    for (const auto& [s, t] : pairs) {
      if (auto d = maker.decide(markov, s, t, recorded.end_of(i))) tally.add(*d);
    }
  }
  return tally.result();
}

}  // namespace dynroute_predict
