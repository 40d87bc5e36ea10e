// The decision stack without shared data: travel times and signal waits, the Markov estimator on
// synthetic chains, the Bayesian scorer, and property tests of every policy and the fallback chain.
#include <doctest/doctest.h>

#include <random>

#include "dynroute/decision/bayes.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/travel_time.hpp"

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

TEST_CASE("the Markov estimator recovers a known transition matrix from a synthetic chain") {
  const int k = 4;
  StateMatrix truth(k, k);
  truth << 0.80, 0.15, 0.05, 0.00,  //
      0.20, 0.60, 0.15, 0.05,       //
      0.05, 0.25, 0.50, 0.20,       //
      0.00, 0.10, 0.30, 0.60;
  constexpr int samples = 200000;
  MarkovOptions o;
  o.beta = 0.0;  // no shrinkage: the edge's own counts only
  MarkovEdgeStates est(std::vector<double>{30.0}, o);
  std::mt19937_64 rng(12);
  int state = 0;
  est.set_state(NodeId(0), state);
  for (int i = 0; i < samples; ++i) {
    std::discrete_distribution<int> next(
        {truth(state, 0), truth(state, 1), truth(state, 2), truth(state, 3)});
    state = next(rng);
    // A speed ratio in the middle of the state's band: 1 - (state + 0.5) / 4.
    est.observe(NodeId(0),
                EdgeState{10.0 * (1.0 - (state + 0.5) / 4.0), 10.0, 0, 0, 30.0 * (1 + state)});
  }
  const StateMatrix p = est.transition_matrix(NodeId(0));
  const double err = (p - truth).cwiseAbs().maxCoeff();
  MESSAGE("max abs error after " << samples << " transitions: " << err);
  CHECK(err < 0.02);
  // The state moments: every state's travel time was 30 (1 + state) exactly.
  CHECK(est.state_time(NodeId(0), 2).mean == doctest::Approx(90.0));
  // Predictions h steps ahead are pi P^h.
  const StateVector pi = est.predict(NodeId(0), 3, 0);
  StateVector want = StateVector::Zero(k);
  want(0) = 1;
  want = want * p * p * p;
  CHECK((pi - want).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(pi.sum() == doctest::Approx(1.0));
}

TEST_CASE("sparse edges borrow their class matrix (shrinkage)") {
  MarkovOptions o;
  o.beta = 5.0;
  MarkovEdgeStates est(std::vector<double>{10.0, 10.0, 10.0}, std::vector<std::uint32_t>{0, 0, 0},
                       o);
  // Edge 0 oscillates between states 0 and 3 many times; edge 2 is never observed.
  for (int i = 0; i < 1000; ++i)
    est.observe(NodeId(0), EdgeState{i % 2 == 0 ? 0.5 : 9.5, 10, 0, 0, -1});
  const StateMatrix cls = est.class_matrix(0);
  const StateMatrix sparse = est.transition_matrix(NodeId(2));
  CHECK((cls - sparse).cwiseAbs().maxCoeff() < 1e-12);  // nothing of its own: the class's matrix
  CHECK(cls(0, 3) > 0.9);
  for (int i = 0; i < 4; ++i) CHECK(sparse.row(i).sum() == doctest::Approx(1.0));
}

TEST_CASE("Markov options and inputs are checked") {
  MarkovOptions o;
  o.thresholds = {0.5, 0.4, 0.9};
  CHECK_THROWS_WITH_AS(MarkovEdgeStates(std::vector<double>{1.0}, o),
                       "MarkovEdgeStates: threshold 0.400000 must lie in (0, 1) and increase",
                       InvalidArgument);
  MarkovEdgeStates ok(std::vector<double>{1.0});
  CHECK_THROWS_WITH_AS(ok.observe(NodeId(3), EdgeState{}),
                       "MarkovEdgeStates::observe: edge 3 is out of range: 1 edges",
                       InvalidArgument);
  CHECK_THROWS_AS(ok.observe(NodeId(0), EdgeState{std::nan(""), 1, 0, 0, -1}), InvalidArgument);
  CHECK_THROWS_WITH_AS(
      MarkovEdgeStates(std::vector<double>{0.0}),
      "MarkovEdgeStates: edge 0 has free-flow time 0.000000; need a finite time > 0",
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
    std::vector<Candidate> scored = cs;
    bayes.scorer().score(scored);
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
    // Deterministic.
    CHECK(bayes.decide(ctx).chosen == b.chosen);
  }
}

TEST_CASE("the Bayesian posterior prefers the faster route and reacts to uncertainty") {
  BayesianScorer scorer;
  std::vector<Candidate> cs(2);
  cs[0].expected_time = 100;
  cs[1].expected_time = 130;
  cs[0].static_cost = cs[1].static_cost = 100;
  cs[0].edges = {"a", "b"};
  cs[1].edges = {"a", "c"};
  scorer.score(cs);
  CHECK(cs[0].posterior > cs[1].posterior);
  const double sure = cs[0].posterior;
  cs[0].variance = cs[1].variance = 2500;  // the same means, far less certain
  scorer.score(cs);
  CHECK(cs[0].posterior > 0.5);
  CHECK(cs[0].posterior < sure);
  // History shifts the prior.
  BayesianScorer remembering(BayesOptions{60.0, 0.9, 5.0});
  for (int i = 0; i < 50; ++i) remembering.record_choice(cs[1]);
  std::vector<Candidate> again = cs;
  remembering.score(again);
  CHECK(again[1].log_prior > again[0].log_prior);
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
  DecisionContext empty;
  empty.vehicle = "v1";
  empty.next_junction.id = "J9";
  CHECK_THROWS_WITH_AS(RuleBasedPolicy{}.decide(empty),
                       "decide: vehicle 'v1' at junction 'J9' has no candidate routes",
                       InvalidArgument);
}
