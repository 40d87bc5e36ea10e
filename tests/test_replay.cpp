// dynroute-predict's replay on a four-interval series written by hand (tests/scripts/tiny.*): the
// baselines' errors worked out on paper, the checks on the series, the horizon check.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "dynroute/io/sumo_edgedata.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "predict/replay.hpp"

namespace test_replay {

using namespace dynroute;

namespace {

const std::string scripts = DYNROUTE_TEST_SCRIPTS;

struct Tiny {
  road::RoadNetwork net = io::read_sumo_net(scripts + "/tiny.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  io::EdgeDataSeries series = io::read_sumo_edgedata(scripts + "/tiny.edgedata.xml", net);
};

}  // namespace

TEST_CASE("the replay scores the baselines as worked out by hand") {
  const Tiny t;
  // E0 (100 m at 10 m/s: 10 s of free flow) measured 11, 14, 10.5, 12 s, entered in every interval;
  // E1 measured once, 400 s with nobody entering: never a truth.
  const double free = 10.0;
  dynroute_predict::ReplayOptions options;
  options.horizons = {1, 2};
  const auto scores = dynroute_predict::replay(t.net, t.tg, t.series, options);
  REQUIRE(scores.size() == 2);
  const auto& h1 = scores[0];
  CHECK(h1.horizon == 1);
  CHECK(h1.pairs == 3);  // truths in intervals 1, 2, 3
  const auto& last = h1.by_predictor[1];
  CHECK(last.mae == doctest::Approx((3.0 + 3.5 + 1.5) / 3));
  CHECK(last.median_ae == doctest::Approx(3.0));
  // EWMA 0.5: 11, then 12.5, then 11.5; against 14, 10.5, 12.
  CHECK(h1.by_predictor[2].mae == doctest::Approx((3.0 + 2.0 + 0.5) / 3));
  // Running mean: 11, 12.5, 11.8333; against 14, 10.5, 12.
  CHECK(h1.by_predictor[3].mae == doctest::Approx((3.0 + 2.0 + 1.0 / 6) / 3));
  CHECK(h1.by_predictor[4].mae ==
        doctest::Approx((std::abs(14 - free) + std::abs(10.5 - free) + std::abs(12 - free)) / 3));
  // Markov: the replay must score forecast(E0, h).point made after each interval, and its interval.
  auto markov = dynroute_predict::replay_predictor(t.net, t.tg, t.series, {});
  const auto data = dynroute_predict::measurements(t.tg, t.series);
  dynroute_predict::IntervalFeed feed(t.tg.graph.num_nodes());
  const NodeId e0 = t.tg.node_of(t.net, "E0");
  const double truths[] = {11, 14, 10.5, 12};
  double error = 0;
  int covered = 0;
  for (int i = 0; i < 3; ++i) {
    feed.load(data[static_cast<std::size_t>(i)]);
    feed.feed(markov);
    const traffic::EdgeForecast f = markov.forecast(e0, 1);
    error += std::abs(f.point - truths[i + 1]);
    covered += f.lower <= truths[i + 1] && truths[i + 1] <= f.upper ? 1 : 0;
  }
  CHECK(h1.by_predictor[0].mae == doctest::Approx(error / 3).epsilon(1e-12));
  CHECK(h1.by_predictor[0].coverage80 == doctest::Approx(covered / 3.0));
  CHECK(std::isnan(last.coverage80));  // baselines give no interval
  CHECK(scores[1].pairs == 2);
  // Last value two intervals ahead: 11 -> 10.5, 14 -> 12.
  CHECK(scores[1].by_predictor[1].mae == doctest::Approx((0.5 + 2.0) / 2));
}

TEST_CASE("a replay needs back-to-back intervals of one period and horizons >= 1") {
  Tiny t;
  CHECK(dynroute_predict::series_period(t.series) == 30.0);
  dynroute_predict::ReplayOptions options;
  options.horizons = {1, 0};
  CHECK_THROWS_WITH_AS(dynroute_predict::replay(t.net, t.tg, t.series, options),
                       "replay: horizon 0 must be >= 1", InvalidArgument);
  io::EdgeDataSeries gap = t.series;
  gap.intervals[2].begin += 30, gap.intervals[2].end += 30;
  gap.intervals[3].begin += 30, gap.intervals[3].end += 30;
  CHECK_THROWS_WITH_AS(dynroute_predict::series_period(gap),
                       (scripts + "/tiny.edgedata.xml: interval 2 begins at 90.000000 s, the one "
                                  "before ended at 60.000000 s; a replay needs back-to-back "
                                  "intervals")
                           .c_str(),
                       InvalidArgument);
  io::EdgeDataSeries uneven = t.series;
  uneven.intervals[1].end = 50;
  CHECK_THROWS_WITH_AS(dynroute_predict::series_period(uneven),
                       (scripts + "/tiny.edgedata.xml: interval [30.000000, 50.000000) is not "
                                  "30.000000 s long like the first; a replay needs one period")
                           .c_str(),
                       InvalidArgument);
  io::EdgeDataSeries empty = t.series;
  empty.intervals.clear();
  CHECK_THROWS_WITH_AS(dynroute_predict::series_period(empty),
                       (scripts + "/tiny.edgedata.xml: the edgeData file has no interval").c_str(),
                       InvalidArgument);
}

}  // namespace test_replay
