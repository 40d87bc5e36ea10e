// Online replay of a recorded SUMO edgeData series: observe interval i, predict interval i + h, and
// score the Markov predictor against the naive baselines a SUMO user already has. Shared by
// dynroute-predict and the tests.
//
//   Truth: the travel time SUMO measured on an edge in interval i + h, on edges that vehicles
//   entered in it (entered > 0).
//   Predictors, all fed the same observations (an interval without a measured time on an edge is
//   an empty edge, free flow):
//     markov     MarkovEdgeStates::forecast(v, h).median; its 10-90 % interval for coverage80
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

// The period of a series whose intervals all have the same length (InvalidArgument otherwise).
inline double series_period(const io::EdgeDataSeries& series) {
  if (series.intervals.empty()) {
    throw InvalidArgument(series.source + ": the edgeData file has no interval");
  }
  const double period = series.intervals.front().end - series.intervals.front().begin;
  for (const auto& interval : series.intervals) {
    if (std::abs(interval.end - interval.begin - period) > 1e-6 * period) {
      throw InvalidArgument(series.source + ": interval [" + std::to_string(interval.begin) + ", " +
                            std::to_string(interval.end) + ") is not " + std::to_string(period) +
                            " s long like the first; a replay needs one period");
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

namespace detail {

// The four baselines, each one value per edge.
class Baselines {
 public:
  Baselines(const road::RoadNetwork& net, const road::TurnGraph& tg)
      : ewma_(net, tg, {0.5, 0.1}),
        free_(traffic::free_flow_times(net, tg)),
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

}  // namespace detail

inline std::vector<HorizonScores> replay(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                         const io::EdgeDataSeries& series,
                                         const ReplayOptions& options) {
  for (int h : options.horizons) {
    if (h < 1) throw InvalidArgument("replay: horizon " + std::to_string(h) + " must be >= 1");
  }
  traffic::MarkovOptions markov_options = options.markov;
  markov_options.interval = series_period(series);
  const auto classes = options.edge_classes ? traffic::edge_classes(net, tg)
                                            : std::vector<std::uint32_t>(tg.graph.num_nodes(), 0);
  traffic::MarkovEdgeStates markov(traffic::free_flow_times(net, tg), classes, markov_options);
  detail::Baselines baselines(net, tg);
  const IntervalMeasurements data = measurements(tg, series);

  const std::size_t horizons = options.horizons.size();
  std::vector<std::array<std::vector<double>, predictor_names.size()>> errors(horizons);
  std::vector<std::size_t> covered(horizons, 0);
  std::vector<double> measured(tg.graph.num_nodes()), entered(tg.graph.num_nodes());
  for (std::size_t i = 0; i < data.size(); ++i) {
    std::fill(measured.begin(), measured.end(), -1.0);
    std::fill(entered.begin(), entered.end(), 0.0);
    for (const Measurement& m : data[i]) {
      measured[m.node.index()] = m.travel_time;
      entered[m.node.index()] = m.entered;
    }
    baselines.observe(measured);
    for (std::uint32_t v = 0; v < tg.graph.num_nodes(); ++v) {
      markov.observe(NodeId(v), {-1, measured[v] > 0 ? -1.0 : 0.0, measured[v], entered[v]});
    }
    for (std::size_t k = 0; k < horizons; ++k) {
      const std::size_t target = i + static_cast<std::size_t>(options.horizons[k]);
      if (target >= data.size()) continue;
      for (const Measurement& truth : data[target]) {
        if (!(truth.entered > 0)) continue;
        const traffic::EdgeForecast f = markov.forecast(truth.node, options.horizons[k]);
        const auto base = baselines.predict(truth.node);
        errors[k][0].push_back(std::abs(f.median - truth.travel_time));
        for (std::size_t b = 0; b < base.size(); ++b) {
          errors[k][b + 1].push_back(std::abs(base[b] - truth.travel_time));
        }
        if (f.lower <= truth.travel_time && truth.travel_time <= f.upper) ++covered[k];
      }
    }
  }
  std::vector<HorizonScores> out(horizons);
  for (std::size_t k = 0; k < horizons; ++k) {
    out[k].horizon = options.horizons[k];
    out[k].pairs = errors[k][0].size();
    for (std::size_t p = 0; p < predictor_names.size(); ++p) {
      out[k].by_predictor[p] = detail::summarise(errors[k][p], covered[k], p == 0);
    }
  }
  return out;
}

}  // namespace dynroute_predict
