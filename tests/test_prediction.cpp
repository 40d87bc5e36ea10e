// Needs ../shared and SUMO. Travel-time series recorded here with SUMO from Grid 4x4, Cologne3 and
// Ingolstadt21 (edgeData, 30 s periods), replayed online as dynroute-predict does:
//   - the Markov predictor against last value, SUMO's smoothing, the running mean and free flow,
//     scored on what SUMO measured, not on the predictor's own output;
//   - the Bayesian posterior's calibration against the travel times driven through the recording.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

#include "dynroute/io/sumo_edgedata.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "predict/calibration.hpp"
#include "predict/replay.hpp"
#include "support/shared_data.hpp"

namespace test_prediction {

using namespace dynroute;
namespace fs = std::filesystem;

namespace {

struct Scenario {
  std::string name;
  std::string folder;  // under data/resco
};

const Scenario scenarios[] = {
    {"Grid 4x4", "grid4x4"}, {"Cologne3", "cologne3"}, {"Ingolstadt21", "ingolstadt21"}};

// One recorded scenario: its net, turn graph and edgeData series (recorded once per process).
struct Recording {
  road::RoadNetwork net;
  road::TurnGraph tg;
  io::EdgeDataSeries series;
};

const Recording& recording(const Scenario& s) {
  static std::map<std::string, Recording> cache;
  if (const auto it = cache.find(s.folder); it != cache.end()) return it->second;
  if (std::getenv("SUMO_HOME") == nullptr) setenv("SUMO_HOME", "/usr/share/sumo", 1);
  const fs::path dir =
      fs::temp_directory_path() / ("dynroute-prediction-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path add = dir / (s.folder + ".add.xml"), out = dir / (s.folder + ".edgedata.xml");
  std::ofstream(add) << "<additional><edgeData id=\"tt\" period=\"30\" file=\"" << out.string()
                     << "\" excludeEmpty=\"false\"/></additional>\n";
  const std::string base = "data/resco/" + s.folder + "/" + s.folder;
  const std::string cmd = "sumo -c '" + testing::shared_path(base + ".sumocfg").string() +
                          "' -a '" + add.string() + "' --no-step-log true --no-warnings true > '" +
                          (dir / "log.txt").string() + "' 2>&1";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "SUMO failed: " << cmd);
  Recording r;
  r.net = io::read_sumo_net(testing::shared_path(base + ".net.xml").string());
  r.tg = road::build_turn_graph(r.net);
  r.series = io::read_sumo_edgedata(out.string(), r.net);
  fs::remove_all(dir);
  return cache.emplace(s.folder, std::move(r)).first->second;
}

}  // namespace

TEST_CASE("the Markov predictor beats every naive baseline on recorded SUMO travel times") {
  for (const Scenario& s : scenarios) {
    CAPTURE(s.name);
    const Recording& r = recording(s);
    REQUIRE(r.series.intervals.size() == 120);  // one hour in 30 s periods
    const auto scores = dynroute_predict::replay(r.net, r.tg, r.series, {});
    REQUIRE(scores.size() == 4);
    for (const auto& h : scores) {
      CAPTURE(h.horizon);
      REQUIRE(h.pairs > 2000);
      const auto& ours = h.by_predictor[0];
      double best_mae = INFINITY, best_median = INFINITY;
      for (std::size_t p = 1; p < h.by_predictor.size(); ++p) {
        best_mae = std::min(best_mae, h.by_predictor[p].mae);
        best_median = std::min(best_median, h.by_predictor[p].median_ae);
      }
      MESSAGE(s.name << " h = " << h.horizon << ": " << h.pairs << " pairs; markov MAE " << ours.mae
                     << " s, median " << ours.median_ae << " s, coverage80 " << ours.coverage80
                     << "; best baseline MAE " << best_mae << " s, median " << best_median << " s");
      const double slack = h.horizon == 1 ? 1.05 : 1.0;  // the targets
      CHECK(ours.mae <= slack * best_mae);
      CHECK(ours.median_ae <= slack * best_median);
      CHECK(ours.coverage80 >= 0.70);
      CHECK(ours.coverage80 <= 0.90);
    }
  }
}

TEST_CASE("the posterior is calibrated: Brier below the uniform posterior and the 0/1 argmin") {
  for (const Scenario& s : scenarios) {
    CAPTURE(s.name);
    const Recording& r = recording(s);
    const auto result = dynroute_predict::calibrate(r.net, r.tg, r.series, {});
    REQUIRE(result.decisions > 500);
    MESSAGE(s.name << ": " << result.decisions << " decisions, Brier posterior "
                   << result.brier_posterior << ", uniform " << result.brier_uniform << ", argmin "
                   << result.brier_argmin);
    for (const auto& b : result.bins) {
      MESSAGE("  posterior [" << b.low << ", " << b.high << "): " << b.decisions
                              << " decisions, mean posterior " << b.mean_posterior << ", fastest "
                              << b.share_fastest);
    }
    MESSAGE("  calibration error (decision-weighted mean gap): " << result.calibration_error);
    CHECK(result.brier_posterior < result.brier_uniform);
    CHECK(result.brier_posterior < result.brier_argmin);
    // Reliability: on average the share really fastest is near the posterior (measured 0.013 to
    // 0.067), and no well-filled bin is far off (Grid 4x4 is under-confident by up to 0.13 in its
    // middle bins: docs/prediction.md).
    CHECK(result.calibration_error < 0.08);
    for (const auto& b : result.bins) {
      if (b.decisions < 100) continue;
      CAPTURE(b.low);
      CHECK(std::abs(b.share_fastest - b.mean_posterior) < 0.15);
    }
  }
}

}  // namespace test_prediction
