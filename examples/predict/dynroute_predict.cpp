// dynroute-predict: how well the Markov edge-state predictor forecasts SUMO's travel times, against
// the baselines a SUMO user already has (last value, SUMO's rerouting smoothing, the running mean,
// free flow), replayed online on a recorded edgeData series.
//
//   examples/predict/record_edgedata.py --sumocfg grid4x4.sumocfg --out edgedata.xml --period 30
//   dynroute-predict --net grid4x4.net.xml --edgedata edgedata.xml --json
//
// Exit status: 0 on success, 2 for bad arguments or unreadable input.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "common/cli_main.hpp"
#include "dynroute/io/sumo_edgedata.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "predict/calibration.hpp"
#include "predict/replay.hpp"

namespace {

struct Options {
  std::string net;
  std::string edgedata;
  dynroute_predict::ReplayOptions replay;
  bool calibration = false;
  dynroute_predict::CalibrationOptions calibration_options;
  bool json = false;
};

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nullptr; }

nlohmann::json scores_json(const std::vector<dynroute_predict::HorizonScores>& scores) {
  nlohmann::json horizons = nlohmann::json::object();
  for (const auto& h : scores) {
    nlohmann::json entry = {{"pairs", h.pairs}};
    for (std::size_t p = 0; p < dynroute_predict::predictor_names.size(); ++p) {
      const auto& s = h.by_predictor[p];
      nlohmann::json one = {{"mae", number_or_null(s.mae)},
                            {"median_ae", number_or_null(s.median_ae)},
                            {"p90_ae", number_or_null(s.p90_ae)}};
      if (p == 0) one["coverage80"] = number_or_null(s.coverage80);
      entry[dynroute_predict::predictor_names[p]] = std::move(one);
    }
    horizons[std::to_string(h.horizon)] = std::move(entry);
  }
  return horizons;
}

nlohmann::json calibration_json(const dynroute_predict::CalibrationResult& r) {
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : r.bins) {
    bins.push_back({{"low", b.low},
                    {"high", b.high},
                    {"decisions", b.decisions},
                    {"mean_posterior", b.mean_posterior},
                    {"share_fastest", b.share_fastest}});
  }
  const auto score = [&](double x) {  // no decision, no score (0 would read as perfect)
    return r.decisions > 0 ? nlohmann::json(x) : nlohmann::json(nullptr);
  };
  return {{"decisions", r.decisions},
          {"calibration_error", score(r.calibration_error)},
          {"brier",
           {{"posterior", score(r.brier_posterior)},
            {"uniform", score(r.brier_uniform)},
            {"argmin", score(r.brier_argmin)}}},
          {"reliability", std::move(bins)}};
}

void print_calibration(const dynroute_predict::CalibrationResult& r) {
  if (r.decisions == 0) {
    std::printf("posterior calibration: no decision could be scored (too short a series?)\n");
    return;
  }
  std::printf(
      "posterior calibration over %zu decisions: Brier %.4f (uniform %.4f, argmin %.4f), "
      "calibration error %.3f\n",
      r.decisions, r.brier_posterior, r.brier_uniform, r.brier_argmin, r.calibration_error);
  std::printf("  %-12s %10s %15s %14s\n", "posterior", "decisions", "mean posterior",
              "share fastest");
  for (const auto& b : r.bins) {
    std::printf("  [%.1f, %.1f)   %10zu %15.3f %14.3f\n", b.low, b.high, b.decisions,
                b.mean_posterior, b.share_fastest);
  }
}

void print_table(const std::vector<dynroute_predict::HorizonScores>& scores) {
  for (const auto& h : scores) {
    std::printf("h = %d intervals, %zu (edge, interval) pairs\n", h.horizon, h.pairs);
    std::printf("  %-10s %10s %10s %10s %11s\n", "predictor", "MAE s", "median s", "p90 s",
                "coverage80");
    for (std::size_t p = 0; p < dynroute_predict::predictor_names.size(); ++p) {
      const auto& s = h.by_predictor[p];
      std::printf("  %-10s %10.2f %10.2f %10.2f", dynroute_predict::predictor_names[p], s.mae,
                  s.median_ae, s.p90_ae);
      if (p == 0) std::printf(" %11.3f", s.coverage80);
      std::printf("\n");
    }
  }
}

void add_options(CLI::App& app, Options& o, bool& one_class) {
  app.add_option("--net", o.net, "the SUMO network (.net.xml, .net.xml.gz)")->required();
  app.add_option("--edgedata", o.edgedata, "an edgeData file recorded on it, one period")
      ->required();
  app.add_option("--horizons", o.replay.horizons, "horizons in intervals (default 1 2 4 10)")
      ->check(driver_kit::positive());
  app.add_option("--thresholds", o.replay.markov.thresholds,
                 "state thresholds on ln(travel time / free flow) (default 0.2 0.7 1.6)");
  app.add_flag("--one-class", one_class, "every edge in one class (default: edge_classes)");
  app.add_option("--min-edge-samples", o.replay.markov.min_edge_samples,
                 "samples before a state's law is the edge's own (default 3)");
  app.add_option("--point-window", o.replay.markov.point_window,
                 "half-width on ln(time) of the point forecast's window, 0: the median (default "
                 "0.15)");
  app.add_option("--spread-calibration-rate", o.replay.markov.calibration_rate,
                 "step of the spread's self-calibration, 0: off (default 0.01)");
  app.add_flag("--calibration", o.calibration,
               "also score the Bayesian posterior on k alternatives between random pairs");
  app.add_option("--decisions", o.calibration_options.decisions_per_interval,
                 "calibration: decisions per interval (default 20)");
  app.add_option("--seed", o.calibration_options.seed,
                 "calibration: seed of the pairs (default 1)");
  app.add_option("--samples", o.calibration_options.samples,
                 "calibration: time draws per candidate, 0: normal laws (default 128)");
  app.add_flag("--json", o.json, "print one JSON object");
}

// Reads the net and the series, replays it (and calibrates) and prints the scores.
void run(const Options& options) {
  Options o = options;
  const dynroute::road::RoadNetwork net = dynroute::io::read_sumo_net(o.net);
  const dynroute::road::TurnGraph tg = dynroute::road::build_turn_graph(net);
  const dynroute::io::EdgeDataSeries series = dynroute::io::read_sumo_edgedata(o.edgedata, net);
  const auto scores = dynroute_predict::replay(net, tg, series, o.replay);
  o.calibration_options.markov = o.replay.markov;
  const auto calibration =
      o.calibration
          ? std::optional(dynroute_predict::calibrate(net, tg, series, o.calibration_options))
          : std::nullopt;
  if (o.json) {
    nlohmann::json out = {{"net", o.net},
                          {"edgedata", o.edgedata},
                          {"period", dynroute_predict::series_period(series)},
                          {"intervals", series.intervals.size()},
                          {"horizons", scores_json(scores)}};
    if (calibration) out["calibration"] = calibration_json(*calibration);
    std::cout << out.dump() << "\n";
  } else {
    print_table(scores);
    if (calibration) print_calibration(*calibration);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynroute-predict: Markov travel-time predictions against naive baselines"};
  Options o;
  bool one_class = false;
  add_options(app, o, one_class);
  return driver_kit::cli_main(
      app, argc, argv, "dynroute-predict", [&] { o.replay.edge_classes = !one_class; },
      [&] {
        run(o);
        return 0;
      });
}
