// Online replay of a recorded SUMO edgeData series: observe interval i, predict interval i + h, and
// score the Markov predictor against the naive baselines a SUMO user already has. Shared by
// dynroute-predict and the tests.
//
//   Truth: the travel time SUMO measured on an edge in interval i + h, on edges that vehicles
//   entered in it (entered > 0).
//   Predictors, all fed the same observations (an interval without a measured time on an edge is
//   an empty edge, free flow):
//     markov     MarkovEdgeStates::forecast(v, h).point; its 10-90 % interval for coverage80
//     last       the value of the latest interval (persistence)
//     ewma       SUMO's rerouting device: TravelTimeModel with adaptation weight 0.5
//     history    the running mean of every measured value of the edge
//     free_flow  length / speed limit
//   Scores per horizon and predictor: mean, median and 90th percentile of the absolute error, and
//   the share of truths inside the 80 % interval (markov only).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "dynroute/io/sumo_edgedata.hpp"
#include "dynroute/road/edge_attributes.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace dynroute_predict {

using namespace dynroute;

inline constexpr std::array<const char*, 5> predictor_names = {"markov", "last", "ewma", "history",
                                                               "free_flow"};

struct ErrorScores {
  double mae = std::numeric_limits<double>::quiet_NaN();
  double median_ae = std::numeric_limits<double>::quiet_NaN();
  double p90_ae = std::numeric_limits<double>::quiet_NaN();
  double coverage80 = std::numeric_limits<double>::quiet_NaN();  // markov only
};

struct HorizonScores {
  int horizon = 0;
  std::size_t pairs = 0;
  std::array<ErrorScores, predictor_names.size()> by_predictor;  // in predictor_names' order
};

struct ReplayOptions {
  std::vector<int> horizons = {1, 2, 4, 10};
  traffic::MarkovOptions markov;  // its interval is set to the series' period
  bool edge_classes = true;       // false: every edge in one class
};

// The series on the turn graph: per interval, the measured (node, time, entered) triples.
struct Measurement {
  NodeId node;
  double travel_time;
  double entered;
};
using IntervalMeasurements = std::vector<std::vector<Measurement>>;

// The period of a series of back-to-back intervals of one length (InvalidArgument otherwise).
inline double series_period(const io::EdgeDataSeries& series) {
  if (series.intervals.empty()) {
    throw InvalidArgument(series.source + ": the edgeData file has no interval");
  }
  const double period = series.intervals.front().end - series.intervals.front().begin;
  if (!(period > 0)) {
    throw InvalidArgument(series.source + ": the first interval has length " +
                          std::to_string(period) + "; a replay needs a period > 0");
  }
  const double slack = 1e-6 * period;
  for (std::size_t i = 0; i < series.intervals.size(); ++i) {
    const auto& interval = series.intervals[i];
    if (std::abs(interval.end - interval.begin - period) > slack) {
      throw InvalidArgument(series.source + ": interval [" + std::to_string(interval.begin) + ", " +
                            std::to_string(interval.end) + ") is not " + std::to_string(period) +
                            " s long like the first; a replay needs one period");
    }
    if (i > 0 && std::abs(interval.begin - series.intervals[i - 1].end) > slack) {
      throw InvalidArgument(series.source + ": interval " + std::to_string(i) + " begins at " +
                            std::to_string(interval.begin) + " s, the one before ended at " +
                            std::to_string(series.intervals[i - 1].end) +
                            " s; a replay needs back-to-back intervals");
    }
  }
  return period;
}

inline IntervalMeasurements measurements(const road::TurnGraph& tg,
                                         const io::EdgeDataSeries& series) {
  IntervalMeasurements out(series.intervals.size());
  for (std::size_t i = 0; i < series.intervals.size(); ++i) {
    for (const io::EdgeDataRecord& r : series.intervals[i].edges) {
      const NodeId v = tg.node[r.edge];
      if (!v.valid() || !(r.travel_time > 0)) continue;  // not drivable, or empty
      out[i].push_back({v, r.travel_time, static_cast<double>(r.entered)});
    }
  }
  return out;
}

// One interval of the series by node, as every predictor is fed it: the measured time (-1 where the
// edge was empty) and the vehicles that entered.
class IntervalFeed {
 public:
  explicit IntervalFeed(std::size_t nodes) : measured_(nodes), entered_(nodes) {}
  void load(const std::vector<Measurement>& interval) {
    std::fill(measured_.begin(), measured_.end(), -1.0);
    std::fill(entered_.begin(), entered_.end(), 0.0);
    for (const Measurement& m : interval) {
      measured_[m.node.index()] = m.travel_time;
      entered_[m.node.index()] = m.entered;
    }
  }
  // Every edge observed: an empty one as an edge without vehicles.
  void feed(traffic::MarkovEdgeStates& markov) const {
    for (std::uint32_t v = 0; v < measured_.size(); ++v) {
      markov.observe(NodeId(v), {-1, measured_[v] > 0 ? -1.0 : 0.0, measured_[v], entered_[v]});
    }
  }
  const std::vector<double>& measured() const noexcept { return measured_; }

 private:
  std::vector<double> measured_, entered_;
};

// The predictor as the replays build it: free-flow times, classes, the series' period.
inline traffic::MarkovEdgeStates replay_predictor(const road::RoadNetwork& net,
                                                  const road::TurnGraph& tg,
                                                  const io::EdgeDataSeries& series,
                                                  traffic::MarkovOptions options,
                                                  bool by_class = true) {
  options.interval = series_period(series);
  auto classes =
      by_class ? road::edge_classes(net, tg) : std::vector<std::uint32_t>(tg.graph.num_nodes(), 0);
  return traffic::MarkovEdgeStates(road::edge_free_flow_times(net, tg), std::move(classes),
                                   std::move(options));
}

namespace detail {

// The four baselines, each one value per edge.
class Baselines {
 public:
  Baselines(const road::RoadNetwork& net, const road::TurnGraph& tg)
      : ewma_(net, tg, {0.5, 0.1}),
        free_(road::edge_free_flow_times(net, tg)),
        last_(free_),
        history_sum_(free_.size(), 0.0),
        history_count_(free_.size(), 0.0) {}

  // measured[v]: the interval's travel time on edge v, -1 where it was empty.
  void observe(const std::vector<double>& measured_by_node) {
    for (std::uint32_t v = 0; v < free_.size(); ++v) {
      const double measured = measured_by_node[v];
      last_[v] = measured > 0 ? measured : free_[v];
      ewma_.observe(NodeId(v), {-1, measured > 0 ? -1.0 : 0.0, measured, -1});
      if (measured > 0) {
        history_sum_[v] += measured;
        history_count_[v] += 1;
      }
    }
  }
  // last, ewma, history, free_flow
  std::array<double, 4> predict(NodeId v) const {
    const std::size_t i = v.index();
    const double history = history_count_[i] > 0 ? history_sum_[i] / history_count_[i] : free_[i];
    return {last_[i], ewma_.edge_time(v), history, free_[i]};
  }

 private:
  traffic::TravelTimeModel ewma_;
  std::vector<double> free_, last_, history_sum_, history_count_;
};

inline ErrorScores summarise(std::vector<double>& errors, std::size_t covered, bool has_interval) {
  ErrorScores s;
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  double sum = 0;
  for (double e : errors) sum += e;
  const auto at = [&](double q) {
    return errors[static_cast<std::size_t>(q * static_cast<double>(errors.size() - 1) + 0.5)];
  };
  s.mae = sum / static_cast<double>(errors.size());
  s.median_ae = at(0.5);
  s.p90_ae = at(0.9);
  if (has_interval)
    s.coverage80 = static_cast<double>(covered) / static_cast<double>(errors.size());
  return s;
}

// The absolute errors of every predictor at one horizon, and the markov interval's hits.
class HorizonErrors {
 public:
  void add(const traffic::EdgeForecast& markov, const std::array<double, 4>& baselines,
           double truth) {
    errors_[0].push_back(std::abs(markov.point - truth));
    for (std::size_t b = 0; b < baselines.size(); ++b) {
      errors_[b + 1].push_back(std::abs(baselines[b] - truth));
    }
    if (markov.lower <= truth && truth <= markov.upper) ++covered_;
  }
  HorizonScores scores(int horizon) {
    HorizonScores out;
    out.horizon = horizon;
    out.pairs = errors_[0].size();
    for (std::size_t p = 0; p < predictor_names.size(); ++p) {
      out.by_predictor[p] = summarise(errors_[p], covered_, p == 0);
    }
    return out;
  }

 private:
  std::array<std::vector<double>, predictor_names.size()> errors_;
  std::size_t covered_ = 0;
};

}  // namespace detail

inline std::vector<HorizonScores> replay(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                         const io::EdgeDataSeries& series,
                                         const ReplayOptions& options) {
  for (int h : options.horizons) {
    if (h < 1) throw InvalidArgument("replay: horizon " + std::to_string(h) + " must be >= 1");
  }
  traffic::MarkovEdgeStates markov =
      replay_predictor(net, tg, series, options.markov, options.edge_classes);
  detail::Baselines baselines(net, tg);
  const IntervalMeasurements data = measurements(tg, series);

  std::vector<detail::HorizonErrors> errors(options.horizons.size());
  IntervalFeed feed(tg.graph.num_nodes());
  for (std::size_t i = 0; i < data.size(); ++i) {
    feed.load(data[i]);
    baselines.observe(feed.measured());
    feed.feed(markov);
    for (std::size_t k = 0; k < options.horizons.size(); ++k) {
      const int h = options.horizons[k];
      const std::size_t target = i + static_cast<std::size_t>(h);
      if (target >= data.size()) continue;
      for (const Measurement& truth : data[target]) {
        if (!(truth.entered > 0)) continue;
        errors[k].add(markov.forecast(truth.node, h), baselines.predict(truth.node),
                      truth.travel_time);
      }
    }
  }
  std::vector<HorizonScores> out;
  for (std::size_t k = 0; k < errors.size(); ++k)
    out.push_back(errors[k].scores(options.horizons[k]));
  return out;
}

}  // namespace dynroute_predict
