// The decision stack without shared data: travel times and signal waits, the Markov estimator on
// synthetic chains, the Bayesian scorer, and property tests of every policy and the fallback chain.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <span>
#include <stdexcept>

#include "dynroute/decision/bayes.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/travel_time.hpp"

namespace test_decision {

using namespace dynroute;
using namespace dynroute::decision;
using namespace dynroute::traffic;

TEST_CASE("expected red wait is r^2 / 2C") {
  CHECK(expected_red_wait(60, 30) == doctest::Approx(7.5));
  CHECK(expected_red_wait(90, 90) == 0.0);
  CHECK(expected_red_wait(100, 0) == doctest::Approx(50.0));
  CHECK_THROWS_WITH_AS(
      expected_red_wait(0, 0),
      "expected_red_wait: cycle 0.000000 and green 0.000000 need cycle > 0 and 0 <= green <= cycle",
      InvalidArgument);
}

namespace {

// A travel time in the middle of state `state`'s band when the thresholds are 0.5, 1.0, 1.5.
double band_time(double free, int state) { return free * std::exp(0.25 + 0.5 * state); }

EdgeObservation measured(double travel_time) { return {-1, -1, travel_time, 1}; }

MarkovOptions four_states() {
  MarkovOptions o;
  o.thresholds = {0.5, 1.0, 1.5};
  o.interval = 10;
  return o;
}

// The Laplace law's quantile, written out here as the oracle of the forecasts.
double laplace_quantile(double location, double spread, double p) {
  return p < 0.5 ? location + spread * std::log(2 * p) : location - spread * std::log(2 * (1 - p));
}

}  // namespace

TEST_CASE("the Markov estimator recovers a known transition matrix from a synthetic chain") {
  const int k = 4;
  StateMatrix truth(k, k);
  truth << 0.80, 0.15, 0.05, 0.00,  //
      0.20, 0.60, 0.15, 0.05,       //
      0.05, 0.25, 0.50, 0.20,       //
      0.00, 0.10, 0.30, 0.60;
  constexpr int samples = 200000;
  MarkovOptions o = four_states();
  o.beta = 0.0;  // no shrinkage: the edge's own counts only
  MarkovEdgeStates est(std::vector<double>{30.0}, o);
  REQUIRE(est.num_states() == k);
  std::mt19937_64 rng(12);
  int state = 0;
  est.set_state(NodeId(0), state);
  for (int i = 0; i < samples; ++i) {
    std::discrete_distribution<int> next(
        {truth(state, 0), truth(state, 1), truth(state, 2), truth(state, 3)});
    state = next(rng);
    est.observe(NodeId(0), measured(band_time(30.0, state)));
    REQUIRE(est.state(NodeId(0)) == state);
  }
  const StateMatrix p = est.transition_matrix(NodeId(0));
  const double err = (p - truth).cwiseAbs().maxCoeff();
  MESSAGE("max abs error after " << samples << " transitions: " << err);
  CHECK(err < 0.02);
  CHECK(est.transitions(NodeId(0)) == samples);
  CHECK(est.state_time(NodeId(0), 2).mean == doctest::Approx(band_time(30.0, 2)));
  // Predictions h steps ahead are pi P^h.
  const StateVector pi = est.predict(NodeId(0), 3, 0);
  StateVector want = StateVector::Zero(k);
  want(0) = 1;
  want = want * p * p * p;
  CHECK((pi - want).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(pi.sum() == doctest::Approx(1.0));
}

TEST_CASE("the first observation of an edge counts no transition; an empty edge is free flow") {
  MarkovEdgeStates est(std::vector<double>{10.0, 10.0}, four_states());
  CHECK(est.state(NodeId(0)) == -1);
  est.observe(NodeId(0), measured(band_time(10.0, 3)));
  CHECK(est.state(NodeId(0)) == 3);
  CHECK(est.transitions(NodeId(0)) == 0);
  est.observe(NodeId(0), EdgeObservation{});  // nothing measured: empty, state 0
  CHECK(est.state(NodeId(0)) == 0);
  CHECK(est.transitions(NodeId(0)) == 1);
  // The class saw exactly one transition, 3 -> 0: alpha = 0.5 gives (1 + 0.5) / (1 + 4 * 0.5).
  CHECK(est.class_matrix(0)(3, 0) == doctest::Approx(1.5 / 3.0));
  // Row 0 has seen nothing: the state persists (free flow stays free flow until seen otherwise).
  CHECK(est.class_matrix(0)(0, 0) == 1.0);
  CHECK(est.class_matrix(0)(0, 3) == 0.0);
  const MarkovEdgeStates fresh(std::vector<double>{10.0}, four_states());
  CHECK(fresh.expected_time(NodeId(0), 4).mean ==
        doctest::Approx(fresh.expected_time(NodeId(0), 0).mean));
}

TEST_CASE("sparse edges borrow their class matrix and laws (shrinkage)") {
  MarkovOptions o = four_states();
  o.beta = 5.0;
  MarkovEdgeStates est(std::vector<double>{10.0, 10.0, 20.0}, std::vector<std::uint32_t>{0, 0, 0},
                       o);
  // Edge 0 oscillates between states 0 and 3 many times; edge 1 moves 0 -> 1 twice; edge 2 is
  // never observed.
  for (int i = 0; i < 1000; ++i) est.observe(NodeId(0), measured(band_time(10.0, i % 2 ? 0 : 3)));
  for (int i = 0; i < 2; ++i) {
    est.set_state(NodeId(1), 0);
    est.observe(NodeId(1), measured(band_time(10.0, 1)));
  }
  const StateMatrix cls = est.class_matrix(0);
  const StateMatrix sparse = est.transition_matrix(NodeId(2));
  CHECK((cls - sparse).cwiseAbs().maxCoeff() < 1e-12);  // nothing of its own: the class's matrix
  CHECK(cls(0, 3) > 0.9);
  for (int i = 0; i < 4; ++i) CHECK(sparse.row(i).sum() == doctest::Approx(1.0));
  // Edge 1's row 0: its own 2 transitions 0 -> 1 plus beta = 5 pseudo-counts of the class's row.
  const StateMatrix own = est.transition_matrix(NodeId(1));
  CHECK(own(0, 1) == doctest::Approx((2 + 5 * cls(0, 1)) / 7).epsilon(1e-12));
  CHECK(own(0, 3) == doctest::Approx(5 * cls(0, 3) / 7).epsilon(1e-12));
  CHECK((own.row(2) - cls.row(2)).cwiseAbs().maxCoeff() < 1e-12);  // a row it never left
  // Edge 2's state laws are its class's ratios to free flow, scaled to its own 20 s.
  CHECK(est.state_time(NodeId(2), 3).mean == doctest::Approx(band_time(20.0, 3)));
  CHECK(est.state_time(NodeId(0), 3).mean == doctest::Approx(band_time(10.0, 3)));
  // A state nothing has shown: the centre of its r interval [1.0, 1.5), times free flow.
  CHECK(est.state_time(NodeId(2), 2).mean == doctest::Approx(20.0 * std::exp(1.25)));
  // The laws on r (what draws and forecasts use) come from the same samples as the means: own,
  // the class's, or the unseen state's interval (here no spread calibration: o's rate is 0.01,
  // so a fresh estimator with rate 0 is compared).
  o.calibration_rate = 0;
  MarkovEdgeStates plain(std::vector<double>{10.0, 10.0, 20.0}, std::vector<std::uint32_t>{0, 0, 0},
                         o);
  for (int i = 0; i < 1000; ++i) plain.observe(NodeId(0), measured(band_time(10.0, i % 2 ? 0 : 3)));
  for (std::uint32_t v = 0; v < 3; ++v) {
    const EdgeLaw law = plain.edge_law(NodeId(v), 0);
    for (int i = 0; i < 4; ++i) {
      CAPTURE(v);
      CAPTURE(i);
      const double free = v == 2 ? 20.0 : 10.0;
      const bool seen = i == 0 || i == 3;  // edge 0's states, which its class shares
      if (!seen) {
        CHECK(law.location[i] ==
              doctest::Approx(std::log(plain.state_time(NodeId(v), i).mean / free)));
        CHECK(law.spread[i] == 0.3);
      } else {
        CHECK(law.spread[i] == 0.02);  // one value per state: the smallest spread
        CHECK(law.location[i] == doctest::Approx(0.25 + 0.5 * i));
      }
    }
  }
}

TEST_CASE("forecasts: the quantiles of a known log-Laplace law, and 80 % coverage on new samples") {
  // Every sample in one state (thresholds far away): the forecast is that state's law.
  MarkovOptions o;
  o.thresholds = {-5.0, 5.0};
  o.calibration_rate = 0;
  const double free = 20, location = 0.6, spread = 0.15;
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> tail(1.0 / spread);
  std::bernoulli_distribution side(0.5);
  const auto draw = [&] { return location + (side(rng) ? tail(rng) : -tail(rng)); };
  MarkovEdgeStates est(std::vector<double>{free}, o);
  for (int i = 0; i < 20000; ++i) est.observe(NodeId(0), measured(free * std::exp(draw())));
  const EdgeForecast f = est.forecast(NodeId(0), 4);
  CHECK(std::abs(std::log(f.median / free) - location) < 0.005);
  CHECK(std::abs(std::log(f.lower / free) - laplace_quantile(location, spread, 0.1)) < 0.005);
  CHECK(std::abs(std::log(f.upper / free) - laplace_quantile(location, spread, 0.9)) < 0.005);
  CHECK(std::abs(std::log(f.point / free) - location) < 0.005);  // one mode: the median

  // A law that drifts wider than it began: the self-calibration keeps about 80 % inside.
  o.calibration_rate = 0.01;
  MarkovEdgeStates adaptive(std::vector<double>{free}, o);
  std::size_t inside = 0, scored = 0;
  for (int i = 0; i < 20000; ++i) {
    const double widen = i < 10000 ? 1.0 : 2.5;
    const double r = location + widen * (draw() - location);
    if (i >= 15000) {
      const EdgeForecast g = adaptive.forecast(NodeId(0), 1);
      const double t = free * std::exp(r);
      inside += (g.lower <= t && t <= g.upper) ? 1 : 0;
      ++scored;
    }
    adaptive.observe(NodeId(0), measured(free * std::exp(r)));
  }
  const double coverage = static_cast<double>(inside) / static_cast<double>(scored);
  MESSAGE("coverage of the 80 % interval after the law widened: " << coverage);
  CHECK(coverage > 0.74);
  CHECK(coverage < 0.86);
}

TEST_CASE(
    "forecasts follow the chain: an alternating edge is calm one interval ahead, jammed two") {
  MarkovOptions o = four_states();
  o.beta = 0;
  o.alpha = 1e-6;
  MarkovEdgeStates est(std::vector<double>{10.0}, o);
  for (int i = 0; i < 2000; ++i) est.observe(NodeId(0), measured(band_time(10.0, i % 2 ? 3 : 0)));
  REQUIRE(est.state(NodeId(0)) == 3);
  CHECK(std::abs(est.forecast(NodeId(0), 1).median - band_time(10.0, 0)) < 0.01);
  CHECK(std::abs(est.forecast(NodeId(0), 2).median - band_time(10.0, 3)) < 0.01);
  CHECK(std::abs(est.forecast(NodeId(0), 7).point - band_time(10.0, 0)) < 0.01);
}

TEST_CASE("the general K path: three states, pi P^h against repeated multiplication") {
  MarkovOptions o;
  o.thresholds = {0.5, 1.5};
  MarkovEdgeStates est(std::vector<double>{10.0}, o);
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<int> state(0, 2);
  for (int i = 0; i < 500; ++i)
    est.observe(NodeId(0), measured(10.0 * std::exp(0.25 + 0.9 * state(rng))));
  const StateMatrix p = est.transition_matrix(NodeId(0));
  REQUIRE(p.rows() == 3);
  for (int h : {1, 5, 13}) {
    StateVector want = StateVector::Zero(3);
    want(1) = 1;
    for (int i = 0; i < h; ++i) want = (want * p).eval();
    CHECK((est.predict(NodeId(0), h, 1) - want).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("the point forecast is the centre of the densest window, not the median of two modes") {
  EdgeLaw law;  // 35 % tightly at free flow, 65 % spread widely around 3 times free flow
  law.states = 2;
  law.free_time = 10;
  law.weight[0] = 0.35, law.weight[1] = 0.65;
  law.location[0] = 0.0, law.location[1] = std::log(3.0);
  law.spread[0] = 0.02, law.spread[1] = 0.8;
  const double median = law.quantile(0.5);
  CHECK(median > 12);  // between the modes
  CHECK(law.densest(0.15, median) == doctest::Approx(10.0));
  // One mode: the densest window is centred on the median.
  law.weight[0] = 0, law.weight[1] = 1;
  CHECK(law.densest(0.15, law.quantile(0.5)) == doctest::Approx(law.quantile(0.5)));
  CHECK(law.quantile(0.5) == doctest::Approx(30.0));
}

TEST_CASE("forecast's point is the densest window's centre of a split law, or its median") {
  // From state 1, the edge is free again (state 0, tightly at 1.05 x) or stays slowed (state 1,
  // widely spread around 2 x): the law splits between a tight and a wide mode.
  MarkovOptions o = four_states();
  o.calibration_rate = 0;
  std::mt19937_64 rng(21);
  std::bernoulli_distribution frees(0.45);
  std::uniform_real_distribution<double> wide(0.5, 0.95);
  MarkovEdgeStates est(std::vector<double>{10.0}, o);
  for (int i = 0; i < 4000; ++i) {
    est.set_state(NodeId(0), 1);
    est.observe(NodeId(0), measured(10.0 * (frees(rng) ? 1.05 : std::exp(wide(rng)))));
  }
  est.set_state(NodeId(0), 1);
  const EdgeLaw law = est.edge_law(NodeId(0), 1);
  const EdgeForecast f = est.forecast(NodeId(0), 1);
  CHECK(f.median == doctest::Approx(law.quantile(0.5)));
  CHECK(f.point == doctest::Approx(law.densest(0.15, f.median)));
  CHECK(std::abs(f.point - 10.5) < 0.1);  // the tight free mode
  CHECK(f.median > 13);                   // between the modes
  o.point_window = 0;
  MarkovEdgeStates median_only(std::vector<double>{10.0}, o);
  median_only.set_state(NodeId(0), 1);
  median_only.observe(NodeId(0), measured(20.0));
  const EdgeForecast g = median_only.forecast(NodeId(0), 2);
  CHECK(g.point == g.median);
}

TEST_CASE("outlook(v, h) is expected_time and edge_law from one prediction") {
  MarkovOptions o = four_states();
  MarkovEdgeStates est(std::vector<double>{6.0, 9.0}, o);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> band(0, 3);
  for (int i = 0; i < 300; ++i) {
    est.observe(NodeId(0), measured(band_time(6.0, band(rng))));
    if (i % 3 == 0) est.observe(NodeId(1), measured(band_time(9.0, band(rng))));
  }
  for (std::uint32_t v : {0u, 1u}) {
    for (int h : {0, 1, 4, 40}) {
      CAPTURE(v);
      CAPTURE(h);
      const EdgeOutlook out = est.outlook(NodeId(v), h);
      const EdgePrediction moments = est.expected_time(NodeId(v), h);
      const EdgeLaw law = est.edge_law(NodeId(v), h);
      CHECK(out.moments.mean == moments.mean);
      CHECK(out.moments.variance == moments.variance);
      REQUIRE(out.law.states == law.states);
      for (int i = 0; i < law.states; ++i) {
        CHECK(out.law.weight[i] == law.weight[i]);
        CHECK(out.law.location[i] == law.location[i]);
        CHECK(out.law.spread[i] == law.spread[i]);
      }
    }
  }
  CHECK_THROWS_WITH_AS(est.outlook(NodeId(2), 1),
                       "MarkovEdgeStates::outlook: edge 2 is out of range: 2 edges",
                       InvalidArgument);
}

TEST_CASE("the draws' exponential: within 2e-7 of std::exp from -87 to 88") {
  double worst = 0;
  for (float x = -87.0f; x <= 88.0f; x += 0.0037f) {
    const double want = std::exp(static_cast<double>(x));
    worst = std::max(worst, std::abs(traffic::detail::exp_float(x) - want) / want);
  }
  MESSAGE("largest relative error: " << worst);
  CHECK(worst < 2e-7);
  CHECK(traffic::detail::exp_float(0.0f) == 1.0f);
}

TEST_CASE("sample against a draw written out here, exponents clamped both ways") {
  EdgeLaw law;
  law.states = 3;
  law.free_time = 12;
  law.weight[0] = 0.5, law.weight[1] = 0.2, law.weight[2] = 0.3;
  law.location[0] = 0.9, law.location[1] = 60.0, law.location[2] = -60.0;
  law.spread[0] = 0.5, law.spread[1] = 9.0, law.spread[2] = 9.0;  // up past 88, down past -87
  const auto& table = traffic::detail::standard_laplace_quantiles();
  std::size_t high = 0, low = 0;
  for (std::uint64_t s = 0; s < 4000; ++s) {
    const std::uint64_t bits = dynroute::detail::splitmix64(s);
    const double u = (static_cast<double>(bits >> 32) + 0.5) / 4294967296.0;
    const int state = u < 0.5 ? 0 : u < 0.7 ? 1 : 2;
    const double exponent = law.location[state] + law.spread[state] * table[bits & 4095];
    high += exponent > 88 ? 1 : 0;
    low += exponent < -87 ? 1 : 0;
    // The exponent is rounded to a float before its exponential, as the draws always were.
    const double want =
        12 * std::exp(static_cast<double>(static_cast<float>(std::clamp(exponent, -87.0, 88.0))));
    const double got = law.sample(bits);
    CAPTURE(s);
    CHECK(got > 0);
    CHECK(std::abs(got - want) <= 2e-7 * want);
  }
  CHECK(high > 0);  // both clamps were reached
  CHECK(low > 0);
}

TEST_CASE("add_samples adds, draw by draw, what sample gives for the same bits") {
  EdgeLaw law;
  law.states = 3;
  law.free_time = 12;
  law.weight[0] = 0.5, law.weight[1] = 0.2, law.weight[2] = 0.3;
  law.location[0] = 0.0, law.location[1] = 0.9, law.location[2] = 60.0;
  law.spread[0] = 0.1, law.spread[1] = 0.5, law.spread[2] = 9.0;
  for (std::size_t n : {0, 1, 63, 64, 128, 150}) {
    CAPTURE(n);
    std::vector<double> draws(n, 5.0);
    law.add_samples(77, 2.5, draws);
    for (std::size_t s = 0; s < n; ++s) {
      CHECK(draws[s] == 5.0 + (2.5 + law.sample(dynroute::detail::splitmix64(77 + s))));
    }
  }
}

TEST_CASE("the pieces of a draw: the state pick, the Laplace CDF, the exponential's ends") {
  using traffic::detail::pick_state;
  const double empty_first[] = {0.0, 0.0, 1.0};
  CHECK(pick_state(empty_first, 3, 0) == 2);  // states of weight 0 are never picked
  const double short_of_one[] = {0.3, 0.6, 0.9};
  CHECK(pick_state(short_of_one, 3, ~std::uint64_t{0}) == 2);  // past the sum: the last state
  CHECK(pick_state(short_of_one, 3, std::uint64_t{0x80000000} << 32) == 1);  // u = 0.5
  using traffic::detail::laplace_cdf;
  CHECK(laplace_cdf(0.0) == 0.5);
  for (double z = -200; z <= 200; z += 0.37) {
    const double exact = z < 0 ? 0.5 * std::exp(z) : 1.0 - 0.5 * std::exp(-z);
    CHECK(std::abs(laplace_cdf(z) - exact) <= 1e-7);
    CHECK(laplace_cdf(z) + laplace_cdf(-z) == doctest::Approx(1.0).epsilon(1e-7));
  }
  CHECK(traffic::detail::exp_float(88.0f) == doctest::Approx(std::exp(88.0)).epsilon(2e-7));
  CHECK(traffic::detail::exp_float(-87.0f) == doctest::Approx(std::exp(-87.0)).epsilon(2e-7));
}

TEST_CASE("a mixture's Laplace CDF is the sum of its components' CDFs, term for term") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> z_of(-120.0, 120.0), w_of(0.0, 1.0);
  for (int states = 1; states <= traffic::max_markov_states; ++states) {
    for (int trial = 0; trial < 200; ++trial) {
      double weight[traffic::max_markov_states], z[traffic::max_markov_states];
      double expected = 0;
      for (int i = 0; i < states; ++i) {
        weight[i] = w_of(rng);
        z[i] = trial % 7 == 0 ? 0.0 : z_of(rng) / (1 + trial % 5 * 10);
        expected += weight[i] * traffic::detail::laplace_cdf(z[i]);
      }
      CHECK(traffic::detail::laplace_mixture_cdf(weight, z, states) == expected);
    }
  }
}

TEST_CASE("the spread calibration's widening, step by step, through both of its bounds") {
  // No state ever has enough samples of its own or of its class: every law is its state's unseen
  // one (locations 0, 0.75, 1.25, 2 on r; spread 0.3 times the widening), so edge 1, never
  // observed, shows the widening exactly. Edge 0 first sees values far outside every state (the
  // widening climbs to its bound e^2), then each state's own location in turn, a fixed cycle its
  // chain learns (the widening falls to e^-1).
  MarkovOptions o = four_states();
  o.calibration_rate = 0.5;
  o.min_edge_samples = 1e9;
  MarkovEdgeStates est(std::vector<double>{10.0, 10.0}, std::vector<std::uint32_t>{0, 1}, o);
  const double locations[] = {0.0, 0.75, 1.25, 2.0};
  double log_widening = 0;
  bool at_top = false, at_bottom = false;
  for (int i = 0; i < 300; ++i) {
    const double r = i < 40 ? (i % 2 ? 10.0 : -10.0) : locations[i % 4];
    if (est.state(NodeId(0)) >= 0) {  // scored against the law forecast one interval before
      const double u = est.edge_law(NodeId(0), 1).cdf_log_ratio(r);
      const bool outside = u < 0.1 || u > 0.9;
      log_widening = std::clamp(log_widening + 0.5 * (outside ? 0.8 : -0.2), -1.0, 2.0);
    }
    est.observe(NodeId(0), measured(10.0 * std::exp(r)));
    at_top |= log_widening == 2.0;
    at_bottom |= log_widening == -1.0;
    CAPTURE(i);
    REQUIRE(est.edge_law(NodeId(1), 1).spread[0] ==
            doctest::Approx(0.3 * std::exp(log_widening)).epsilon(1e-12));
  }
  CHECK(at_top);
  CHECK(at_bottom);
}

TEST_CASE("draws follow the edge's predictive law, and routes share the draws of shared edges") {
  // A law of two states, written by hand: the draws' empirical CDF must match its CDF.
  EdgeLaw law;
  law.states = 2;
  law.free_time = 10;
  law.weight[0] = 0.7, law.weight[1] = 0.3;
  law.location[0] = 0.1, law.location[1] = 1.5;
  law.spread[0] = 0.05, law.spread[1] = 0.4;
  std::vector<double> draws;
  std::mt19937_64 bits(9);
  for (int s = 0; s < 100000; ++s) draws.push_back(law.sample(bits()));
  std::sort(draws.begin(), draws.end());
  double worst = 0;
  for (std::size_t i = 0; i < draws.size(); i += 97) {
    const double empirical = (static_cast<double>(i) + 0.5) / static_cast<double>(draws.size());
    worst = std::max(worst, std::abs(empirical - law.cdf_log_ratio(std::log(draws[i] / 10))));
  }
  MESSAGE("largest CDF gap over 100,000 draws: " << worst);
  CHECK(worst < 0.01);
  CHECK(law.quantile(0.5) == doctest::Approx(draws[draws.size() / 2]).epsilon(0.01));

  // Edge 0 varies a lot, edges 1 and 2 little. Routes {0, 1} and {0, 2} share edge 0's draws, so
  // their difference varies like edges 1 and 2 alone.
  MarkovOptions o = four_states();
  o.calibration_rate = 0;
  MarkovEdgeStates est(std::vector<double>{10.0, 10.0, 10.0}, o);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> wide(0.5, 0.99), narrow(0.0, 0.02);
  for (int i = 0; i < 500; ++i) {
    est.observe(NodeId(0), measured(10.0 * std::exp(wide(rng))));
    est.observe(NodeId(1), measured(10.0 * std::exp(narrow(rng))));
    est.observe(NodeId(2), measured(10.0 * std::exp(narrow(rng))));
  }
  std::vector<double> first(2000), second(2000);
  const std::vector<NodeId> route1 = {NodeId(0), NodeId(1)}, route2 = {NodeId(0), NodeId(2)};
  est.predict_path(route1, {}, 0, first);
  est.predict_path(route2, {}, 0, second);
  const auto variance = [](const std::vector<double>& x) {
    double mean = 0, m2 = 0;
    for (double v : x) mean += v / static_cast<double>(x.size());
    for (double v : x) m2 += (v - mean) * (v - mean);
    return m2 / static_cast<double>(x.size() - 1);
  };
  std::vector<double> difference(first.size());
  for (std::size_t s = 0; s < first.size(); ++s) difference[s] = first[s] - second[s];
  // Each of edges 1 and 2 alone, drawn with the same numbers (their horizon does not change their
  // law here: both stay free).
  std::vector<double> only1(2000), only2(2000);
  est.predict_path(std::vector<NodeId>{NodeId(1)}, {}, 0, only1);
  est.predict_path(std::vector<NodeId>{NodeId(2)}, {}, 0, only2);
  const double alone = variance(only1) + variance(only2);
  MESSAGE("variance of one route " << variance(first) << ", of the difference "
                                   << variance(difference) << ", of edges 1 and 2 " << alone);
  CHECK(variance(first) > 20 * variance(difference));
  CHECK(std::abs(variance(difference) - alone) < 0.25 * alone);
  std::vector<double> again(2000);
  est.predict_path(route1, {}, 0, again);
  CHECK(again == first);  // deterministic
}

TEST_CASE("predict_path: junction times, signal waits and the start offset move the clock") {
  // Edge 1 alternates deterministically between states 0 and 3, one interval of 10 s each.
  MarkovOptions o = four_states();
  o.beta = 0;
  o.alpha = 1e-6;
  MarkovEdgeStates est(std::vector<double>{4.0, 10.0}, std::vector<std::uint32_t>{0, 1}, o);
  for (int i = 0; i < 2000; ++i) est.observe(NodeId(1), measured(band_time(10.0, i % 2 ? 3 : 0)));
  REQUIRE(est.state(NodeId(1)) == 3);
  // Edge 0 runs at about 2.1 times its 4 s of free flow (8.47 s): its predicted mean, not its
  // free-flow time, moves the clock.
  for (int i = 0; i < 50; ++i) est.observe(NodeId(0), measured(band_time(4.0, 1)));
  const double edge0 = est.expected_time(NodeId(0), 1).mean;
  REQUIRE(edge0 == doctest::Approx(band_time(4.0, 1)));
  const double calm = est.state_time(NodeId(1), 0).mean, jam = est.state_time(NodeId(1), 3).mean;
  const std::vector<NodeId> route = {NodeId(0), NodeId(1)};
  // Edge 1 is entered 8.47 s into the next interval (1 ahead): state 0, calm.
  CHECK(est.predict_path(route, {}).mean == doctest::Approx(edge0 + calm));
  // Alone it is entered at once, in the next interval; exactly one interval later, in the one
  // after.
  const std::vector<NodeId> only1 = {NodeId(1)};
  CHECK(est.predict_path(only1, {}).mean == doctest::Approx(calm));
  CHECK(est.predict_path(only1, {}, 10.0).mean == doctest::Approx(jam));
  CHECK(est.predict_path(only1, {}, 1e12).mean > 0);  // a horizon past int: capped, not UB
  // 2 s later it is entered in the interval after (2 ahead): jammed. (Had the clock used edge 0's
  // free-flow time, 4 + 2 s would still be calm.)
  CHECK(est.predict_path(route, {}, 2.0).mean == doctest::Approx(edge0 + jam));
  // A 10 s signal wait before edge 1 does the same, and counts in the total.
  const std::vector<double> delays = {0.0, 10.0};
  CHECK(est.predict_path(route, delays).mean == doctest::Approx(edge0 + 10.0 + jam));
  // The draws count the delays too: starting 10 s later instead, edge 1 is in the same interval and
  // every draw is exactly the 10 s of the delay shorter.
  std::vector<double> with(64), without(64);
  est.predict_path(route, delays, 0, with);
  est.predict_path(route, {}, 10.0, without);
  for (std::size_t s = 0; s < with.size(); ++s) {
    CHECK(with[s] - without[s] == doctest::Approx(10.0));
  }
  CHECK_THROWS_WITH_AS(est.predict_path(route, std::vector<double>{1.0}),
                       "MarkovEdgeStates::predict_path: 2 edges but 1 delays", InvalidArgument);
  CHECK_THROWS_WITH_AS(est.predict_path(route, std::vector<double>{0.0, std::nan("")}),
                       "MarkovEdgeStates::predict_path: delay 1 is nan; delays must be finite and "
                       ">= 0",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(
      est.predict_path(route, {}, -1.0),
      "MarkovEdgeStates::predict_path: start offset -1.000000 must be finite and >= 0",
      InvalidArgument);
}

TEST_CASE("Markov options and inputs are checked") {
  struct Case {
    const char* name;
    MarkovOptions options;
    const char* message;
  };
  const auto with = [](auto change) {
    MarkovOptions o;
    change(o);
    return o;
  };
  const Case cases[] = {
      {"decreasing", with([](MarkovOptions& o) {
         o.thresholds = {0.5, 0.4, 0.9};
       }),
       "MarkovEdgeStates: threshold 1 is 0.400000; thresholds must be finite and increase"},
      {"NaN threshold", with([](MarkovOptions& o) { o.thresholds = {std::nan("")}; }),
       "MarkovEdgeStates: threshold 0 is nan; thresholds must be finite and increase"},
      {"one state", with([](MarkovOptions& o) { o.thresholds = {}; }),
       "MarkovEdgeStates: 0 thresholds give 1 states, outside [2, 8]"},
      {"nine states", with([](MarkovOptions& o) { o.thresholds = {1, 2, 3, 4, 5, 6, 7, 8}; }),
       "MarkovEdgeStates: 8 thresholds give 9 states, outside [2, 8]"},
      {"alpha", with([](MarkovOptions& o) { o.alpha = 0; }),
       "MarkovEdgeStates: alpha must be finite and > 0"},
      {"infinite alpha", with([](MarkovOptions& o) { o.alpha = INFINITY; }),
       "MarkovEdgeStates: alpha must be finite and > 0"},
      {"beta", with([](MarkovOptions& o) { o.beta = -1; }),
       "MarkovEdgeStates: beta must be finite and >= 0"},
      {"infinite beta", with([](MarkovOptions& o) { o.beta = INFINITY; }),
       "MarkovEdgeStates: beta must be finite and >= 0"},
      {"interval", with([](MarkovOptions& o) { o.interval = 0; }),
       "MarkovEdgeStates: interval 0.000000 must be finite and > 0"},
      {"samples", with([](MarkovOptions& o) { o.min_edge_samples = 0.5; }),
       "MarkovEdgeStates: min_edge_samples must be >= 1"},
      {"window", with([](MarkovOptions& o) { o.point_window = -0.1; }),
       "MarkovEdgeStates: point_window -0.100000 must be finite and >= 0"},
      {"rate", with([](MarkovOptions& o) { o.calibration_rate = INFINITY; }),
       "MarkovEdgeStates: calibration_rate inf must be finite and >= 0"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    CHECK_THROWS_WITH_AS(MarkovEdgeStates(std::vector<double>{1.0}, c.options), c.message,
                         InvalidArgument);
  }
  CHECK_THROWS_WITH_AS(
      MarkovEdgeStates(std::vector<double>{1.0, 2.0}, std::vector<std::uint32_t>{0}),
      "MarkovEdgeStates: 2 edges but 1 class ids", InvalidArgument);
  CHECK_THROWS_WITH_AS(
      MarkovEdgeStates(std::vector<double>{0.0}),
      "MarkovEdgeStates: edge 0 has free-flow time 0.000000; need a finite time > 0",
      InvalidArgument);
  MarkovEdgeStates ok(std::vector<double>{1.0});
  CHECK_THROWS_WITH_AS(ok.observe(NodeId(3), EdgeObservation{}),
                       "MarkovEdgeStates::observe: edge 3 is out of range: 1 edges",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.observe(NodeId::invalid(), EdgeObservation{}),
                       "MarkovEdgeStates::observe: edge <invalid> is out of range: 1 edges",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.observe(NodeId(0), EdgeObservation{std::nan(""), 1, -1, -1}),
                       "MarkovEdgeStates::observe: edge 0 has mean_speed NaN; observations must be "
                       "finite "
                       "(negative: not known)",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.state_time(NodeId(0), 6),
                       "MarkovEdgeStates::state_time: state 6 is outside [0, 4)", InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.state_time(NodeId(1), 0),
                       "MarkovEdgeStates::state_time: edge 1 is out of range: 1 edges",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.predict(NodeId(0), 1, 9),
                       "MarkovEdgeStates::predict: state 9 is outside [0, 4)", InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.predict(NodeId(0), -2), "MarkovEdgeStates::predict: h -2 < 0",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.set_state(NodeId(0), 4),
                       "MarkovEdgeStates::set_state: state 4 is outside [0, 4)", InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.class_matrix(1),
                       "MarkovEdgeStates::class_matrix: class 1 is out of range: 1 classes",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(ok.predict_path(std::vector<NodeId>{NodeId(5)}, {}),
                       "MarkovEdgeStates::predict_path: edge 5 is out of range: 1 edges",
                       InvalidArgument);
}

namespace {

DecisionContext random_context(std::mt19937_64& rng) {
  DecisionContext ctx;
  ctx.vehicle = "veh";
  ctx.next_junction = {"J", "traffic_light", true};
  ctx.target_edge = "T";
  std::uniform_int_distribution<int> count(1, 5), lights(0, 6), coin(0, 3);
  std::uniform_real_distribution<double> time(50, 400), var(0, 400);
  const int n = count(rng);
  ctx.preferences.mandatory = {"M"};
  ctx.preferences.avoid = {"X"};
  for (int i = 0; i < n; ++i) {
    Candidate c;
    std::string middle = "e";  // (appended: GCC 12 warns falsely on "e" + std::string)
    middle += std::to_string(i);
    c.edges = {"S", middle, "T"};
    c.expected_time = std::round(time(rng) / 10) * 10;  // ties happen
    c.static_cost = c.expected_time * 0.8;
    c.variance = var(rng);
    c.traffic_lights = lights(rng);
    if (coin(rng) == 0) c.forbidden_hit = {"X"};
    if (coin(rng) == 0) c.mandatory_covered = {"M"};
    ctx.candidates.push_back(c);
  }
  return ctx;
}

struct AlwaysFails {
  std::string_view name() const { return "llm"; }
  Decision decide(const DecisionContext&) { throw PolicyFailure("timed out after 2 s"); }
};
static_assert(DecisionPolicy<AlwaysFails>);

struct ChoosesNothing {  // answers with an index past the candidates
  std::string_view name() const { return "broken"; }
  Decision decide(const DecisionContext& ctx) { return {ctx.candidates.size() + 3, {}}; }
};

struct Crashes {  // fails with something other than PolicyFailure
  Decision decide(const DecisionContext&) { throw std::logic_error("bug in the policy"); }
};

}  // namespace

TEST_CASE("policy properties on random candidate sets") {
  std::mt19937_64 rng(2024);
  ArgminPolicy argmin;
  RuleBasedPolicy rules;
  BayesianPolicy bayes;
  for (int round = 0; round < 3000; ++round) {
    const DecisionContext ctx = random_context(rng);
    const auto& cs = ctx.candidates;
    // Argmin picks a minimum of expected time.
    const Decision a = argmin.decide(ctx);
    for (const auto& c : cs) CHECK(cs[a.chosen].expected_time <= c.expected_time);
    // A forbidden candidate is never chosen while a legal one exists (rules and Bayes).
    const bool any_legal = std::any_of(cs.begin(), cs.end(),
                                       [](const Candidate& c) { return c.forbidden_hit.empty(); });
    const Decision r = rules.decide(ctx);
    const Decision b = bayes.decide(ctx);
    if (any_legal) {
      CHECK(cs[r.chosen].forbidden_hit.empty());
      CHECK(cs[b.chosen].forbidden_hit.empty());
    }
    // Rules: among the admissible ones, the fastest.
    for (std::size_t i : admissible(ctx)) CHECK(cs[r.chosen].expected_time <= cs[i].expected_time);
    // Posteriors sum to 1 and every term is finite.
    const std::vector<CandidateScore> scored = bayes.scorer().score(cs);
    REQUIRE(scored.size() == cs.size());
    double sum = 0;
    for (const auto& c : scored) {
      CHECK(std::isfinite(c.log_prior));
      CHECK(std::isfinite(c.log_likelihood));
      sum += c.posterior;
    }
    CHECK(sum == doctest::Approx(1.0).epsilon(1e-12));
    // The rationale names one counterfactual per rejected candidate, and a text.
    CHECK(r.rationale.rejected.size() == cs.size() - 1);
    CHECK_FALSE(r.rationale.text.empty());
  }
}

TEST_CASE("scores over a pool: by candidate, zero outside it, normalised over it") {
  std::vector<Candidate> cs(3);
  for (std::size_t i = 0; i < 3; ++i) {
    cs[i].expected_time = 100 + 10.0 * static_cast<double>(i);
    cs[i].variance = 25;
    cs[i].static_cost = 90;
  }
  const std::vector<std::size_t> pool = {1, 2};
  const std::vector<CandidateScore> s = BayesianScorer{}.score(cs, pool);
  const std::vector<Candidate> alone = {cs[1], cs[2]};
  const std::vector<CandidateScore> two = BayesianScorer{}.score(alone);
  REQUIRE(s.size() == 3);
  CHECK(s[0].posterior == 0);
  CHECK(s[0].log_prior == 0);
  CHECK(s[0].log_likelihood == 0);
  CHECK(s[1].posterior == doctest::Approx(two[0].posterior));
  CHECK(s[2].posterior == doctest::Approx(two[1].posterior));
  CHECK(s[1].posterior > s[2].posterior);
  CHECK(s[1].posterior + s[2].posterior == doctest::Approx(1.0));
  CHECK(posteriors(s) == std::vector<double>{0.0, s[1].posterior, s[2].posterior});
  const std::vector<std::size_t> bad = {1, 3};
  CHECK_THROWS_WITH_AS(BayesianScorer{}.score(cs, bad),
                       "BayesianScorer: pool index 3 of 3 candidates", InvalidArgument);
  // The policy's pool: the admissible candidates. The fastest uses a forbidden edge.
  DecisionContext ctx;
  ctx.candidates = cs;
  ctx.candidates[0].forbidden_hit = {"X"};
  ctx.preferences.avoid = {"X"};
  const Decision d = BayesianPolicy{}.decide(ctx);
  CHECK(d.chosen == 1);
  CHECK(d.rationale.scores[0].posterior == 0);
  CHECK(d.rationale.scores[1].posterior + d.rationale.scores[2].posterior == doctest::Approx(1.0));
  CHECK(d.rationale.text.find("Posterior: path2 > path3 > path1.") != std::string::npos);
}

TEST_CASE("the Bayesian policy breaks a tie of posteriors by expected time, then by order") {
  DecisionContext ctx;
  ctx.candidates.resize(2);
  for (auto& c : ctx.candidates) c.time_samples = {100, 110, 120};  // equal draws: equal posterior
  ctx.candidates[0].expected_time = 120;
  ctx.candidates[1].expected_time = 100;
  const Decision d = BayesianPolicy{}.decide(ctx);
  REQUIRE(d.rationale.scores[0].posterior == d.rationale.scores[1].posterior);
  CHECK(d.chosen == 1);
  ctx.candidates[0].expected_time = 100;
  CHECK(BayesianPolicy{}.decide(ctx).chosen == 0);
}

TEST_CASE("P(fastest) matches the closed form for two candidates and Monte Carlo for more") {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> mean(50, 150), log_sd(std::log(0.5), std::log(80.0));
  const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  for (int round = 0; round < 500; ++round) {  // two candidates: P(T0 < T1) = Phi(dmu / sd)
    const std::vector<double> mu = {mean(rng), mean(rng)};
    const std::vector<double> sd = {std::exp(log_sd(rng)), std::exp(log_sd(rng))};
    const auto p = probability_fastest(mu, sd);
    CHECK(std::abs(p[0] - phi((mu[1] - mu[0]) / std::hypot(sd[0], sd[1]))) < 1e-6);
    CHECK(p[0] + p[1] == doctest::Approx(1.0));
  }
  for (int round = 0; round < 30; ++round) {  // 3 to 5 candidates: sampled
    const std::size_t n = 3 + static_cast<std::size_t>(round % 3);
    std::vector<double> mu(n), sd(n);
    for (std::size_t i = 0; i < n; ++i) {
      mu[i] = mean(rng);
      sd[i] = std::exp(log_sd(rng));
    }
    const auto p = probability_fastest(mu, sd);
    constexpr int samples = 40000;
    std::vector<double> wins(n, 0);
    std::normal_distribution<double> unit;
    for (int s = 0; s < samples; ++s) {
      std::size_t best = 0;
      double best_time = INFINITY;
      for (std::size_t i = 0; i < n; ++i) {
        const double t = mu[i] + sd[i] * unit(rng);
        if (t < best_time) best_time = t, best = i;
      }
      wins[best] += 1;
    }
    for (std::size_t i = 0; i < n; ++i) {
      CAPTURE(round);
      CAPTURE(i);
      CHECK(std::abs(p[i] - wins[i] / samples) < 0.012);
    }
  }
}

TEST_CASE("the posterior prefers the faster route, does not saturate, and learns from history") {
  BayesianScorer scorer;
  std::vector<Candidate> cs(2);
  cs[0].nodes = {NodeId(1), NodeId(2)};
  cs[1].nodes = {NodeId(1), NodeId(3)};
  cs[0].expected_time = 100;
  cs[1].expected_time = 101;
  cs[0].variance = cs[1].variance = 100;  // 1 s apart, 10 s of spread each
  cs[0].static_cost = cs[1].static_cost = 80;
  std::vector<CandidateScore> s = scorer.score(cs);
  CHECK(s[0].posterior > 0.5);
  CHECK(s[0].posterior < 0.6);  // Phi(1 / sqrt(200 + 2)) = 0.528
  CHECK(s[0].posterior == doctest::Approx(0.528).epsilon(0.005));
  CHECK(s[0].log_prior == doctest::Approx(std::log(0.5)));  // no history: uniform
  cs[1].expected_time = 160;  // far apart relative to the spread: nearly sure
  s = scorer.score(cs);
  CHECK(s[0].posterior > 0.99);

  // History: route 1 was driven 5 times in 40 s; route 0 never. estimate = (200 + 2 * 80) / 7.
  RouteHistory history;
  for (int i = 0; i < 5; ++i) history.record(cs[1].nodes, 40.0);
  CHECK(history.trips(cs[1].nodes) == 5);
  CHECK(history.trips(cs[0].nodes) == 0);
  CHECK(history.estimate(cs[1].nodes, 80) == doctest::Approx(360.0 / 7));
  CHECK(history.estimate(cs[0].nodes, 80) == 80.0);
  cs[1].expected_time = 101;
  s = scorer.score(cs, &history);
  CHECK(s[1].log_prior - s[0].log_prior == doctest::Approx((80 - 360.0 / 7) / 60.0));
  CHECK(s[1].posterior > s[0].posterior);  // the likelihood nearly ties; history decides
  // Through the policy, which the caller hands the history it owns.
  DecisionContext ctx;
  ctx.candidates = cs;
  CHECK(BayesianPolicy{}.decide(ctx).chosen == 0);
  CHECK(BayesianPolicy({}, &history).decide(ctx).chosen == 1);
  CHECK_THROWS_WITH_AS(history.record(cs[0].nodes, std::nan("")),
                       "RouteHistory::record: realised time nan s must be finite and > 0",
                       InvalidArgument);
  CHECK_THROWS_AS(history.record({}, 10.0), InvalidArgument);
}

TEST_CASE("P(fastest) from draws: wins shared on ties, half a win each, inputs checked") {
  const std::vector<double> a = {1, 2, 3}, b = {2, 2, 1};
  // a wins draw 0, they tie on draw 1, b wins draw 2: (1 + 0.5 + 0.5) / (3 + 1) each.
  const auto even = probability_fastest({std::span<const double>(a), std::span<const double>(b)});
  CHECK(even[0] == doctest::Approx(0.5));
  CHECK(even[1] == doctest::Approx(0.5));
  const std::vector<double> fast = {1, 1}, slow = {2, 2};
  const auto sure =
      probability_fastest({std::span<const double>(fast), std::span<const double>(slow)});
  CHECK(sure[0] == doctest::Approx(2.5 / 3));  // never 1: half a win keeps the other possible
  CHECK(sure[1] == doctest::Approx(0.5 / 3));
  CHECK_THROWS_WITH_AS(
      probability_fastest({std::span<const double>(a), std::span<const double>(fast)}),
      "probability_fastest: candidate 1 has 2 draws, candidate 0 has 3", InvalidArgument);
  const std::vector<double> mu = {1, 2}, sd = {1, 0};
  CHECK_THROWS_WITH_AS(probability_fastest(mu, sd),
                       "probability_fastest: candidate 1 has mean 2.000000 and deviation "
                       "0.000000; need finite values, deviation > 0",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(probability_fastest(mu, std::vector<double>{1.0}),
                       "probability_fastest: 2 means but 1 deviations", InvalidArgument);
}

TEST_CASE("the Bayesian policy decides on the draws when the candidates carry them") {
  // Candidate 1 is faster in 99 draws of 100, but one rare 2595 s draw lifts its mean to 120 s,
  // above candidate 0's 105 s: the means say candidate 0, the draws candidate 1.
  DecisionContext ctx;
  ctx.candidates.resize(2);
  ctx.candidates[0].expected_time = 105;
  ctx.candidates[1].expected_time = 120;
  for (int s = 0; s < 100; ++s) {
    ctx.candidates[0].time_samples.push_back(105);
    ctx.candidates[1].time_samples.push_back(s == 0 ? 2595 : 95);
  }
  const Decision d = BayesianPolicy{}.decide(ctx);
  CHECK(d.chosen == 1);
  CHECK(d.rationale.scores[1].posterior == doctest::Approx(99.5 / 101));
  REQUIRE(d.rationale.rankings.size() == 3);  // the posterior ranks too
  CHECK(d.rationale.rankings[2].order[0] == 1);
  CHECK(d.rationale.text.find("largest posterior 98.5 %") != std::string::npos);
  CHECK(ArgminPolicy{}.decide(ctx).chosen == 0);  // the means
  // Without draws the normal laws decide, on the means.
  for (auto& c : ctx.candidates) c.time_samples.clear();
  CHECK(BayesianPolicy{}.decide(ctx).chosen == 0);
  // Draws of unequal length are not used: the normal laws decide (15 s apart, 1.4 s of spread).
  ctx.candidates[0].time_samples = {105};
  const Decision normal = BayesianPolicy{}.decide(ctx);
  CHECK(normal.chosen == 0);
  CHECK(normal.rationale.scores[0].posterior > 0.999);
}

TEST_CASE("scorer and history options are checked, and the history's pseudo-trips shrink") {
  CHECK_THROWS_WITH_AS(BayesianScorer(BayesOptions{0.0, 1.0}),
                       "BayesianScorer: temperature must be > 0", InvalidArgument);
  CHECK_THROWS_WITH_AS(BayesianScorer(BayesOptions{60.0, 0.0}), "BayesianScorer: noise must be > 0",
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(RouteHistory(0.0),
                       "RouteHistory: pseudo_trips 0.000000 must be finite and > 0",
                       InvalidArgument);
  RouteHistory history(8.0);
  const std::vector<NodeId> route = {NodeId(4), NodeId(9)};
  for (int i = 0; i < 2; ++i) history.record(route, 30.0);
  CHECK(history.estimate(route, 130.0) == doctest::Approx((60.0 + 8 * 130.0) / 10));
  CHECK(history.routes() == 1);
  std::vector<Candidate> cs(1);
  cs[0].expected_time = std::nan("");
  CHECK_THROWS_AS(BayesianScorer{}.score(cs), InvalidArgument);
  cs[0].expected_time = 10;
  cs[0].time_samples = {5, -1};
  CHECK_THROWS_WITH_AS(BayesianScorer{}.score(cs),
                       "BayesianScorer: candidate 0 has a time sample -1.000000; need finite "
                       "times >= 0",
                       InvalidArgument);
}

TEST_CASE("the fallback chain takes the first policy that succeeds and says why") {
  std::mt19937_64 rng(5);
  const DecisionContext ctx = random_context(rng);
  FallbackChain chain(AlwaysFails{}, RuleBasedPolicy{});
  const Decision d = chain.decide(ctx);
  CHECK(d.chosen == RuleBasedPolicy{}.decide(ctx).chosen);
  REQUIRE(d.rationale.fallbacks.size() == 1);
  CHECK(d.rationale.fallbacks[0] == "llm: timed out after 2 s");
  CHECK(d.rationale.policy == "rules");
  FallbackChain nothing(AlwaysFails{});
  CHECK_THROWS_WITH_AS(nothing.decide(ctx),
                       "every policy of the chain failed: llm: timed out after 2 s", PolicyFailure);
  // Several failures are listed in order; an index past the candidates is a failure too.
  FallbackChain two(ChoosesNothing{}, AlwaysFails{});
  CHECK_THROWS_WITH_AS(two.decide(ctx),
                       ("every policy of the chain failed: broken: chose candidate " +
                        std::to_string(ctx.candidates.size() + 3) + " of " +
                        std::to_string(ctx.candidates.size()) + "; llm: timed out after 2 s")
                           .c_str(),
                       PolicyFailure);
  // Anything but a PolicyFailure is a bug, not a fallback: it passes through.
  FallbackChain crashing(Crashes{}, RuleBasedPolicy{});
  CHECK_THROWS_WITH_AS(crashing.decide(ctx), "bug in the policy", std::logic_error);
  DecisionContext empty;
  empty.vehicle = "v1";
  empty.next_junction.id = "J9";
  CHECK_THROWS_WITH_AS(RuleBasedPolicy{}.decide(empty),
                       "decide: vehicle 'v1' at junction 'J9' has no candidate routes",
                       InvalidArgument);
}

}  // namespace test_decision
