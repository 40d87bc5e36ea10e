// decision::rationale_data and rationale_text (decision/rationale.hpp): the data on a context
// worked out by hand, and a text that follows from the data alone.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "dynroute/decision/rationale.hpp"

namespace rationale_test {

using namespace dynroute;

decision::Candidate candidate(double time, int lights, std::vector<std::string> forbidden,
                              std::vector<std::string> mandatory) {
  decision::Candidate c;
  c.expected_time = time;
  c.traffic_lights = lights;
  c.forbidden_hit = std::move(forbidden);
  c.mandatory_covered = std::move(mandatory);
  return c;
}

// path1: 100 s, 2 lights; path2: 90 s, 3 lights, uses the forbidden X; path3: 95 s, 2 lights,
// misses the mandatory M.
decision::DecisionContext context() {
  decision::DecisionContext ctx;
  ctx.vehicle = "v";
  ctx.target_edge = "T";
  ctx.next_junction = {"J", "priority", false};
  ctx.preferences.mandatory = {"M"};
  ctx.preferences.avoid = {"X"};
  ctx.candidates = {candidate(100, 2, {}, {"M"}), candidate(90, 3, {"X"}, {"M"}),
                    candidate(95, 2, {}, {})};
  return ctx;
}
// The context's posterior, by candidate.
const std::vector<double> posterior = {0.2, 0.5, 0.3};

TEST_CASE("rationale data: rankings, violations and why each other candidate lost") {
  const decision::DecisionContext ctx = rationale_test::context();
  const decision::Rationale r =
      decision::rationale_data(ctx, 0, "rules", rationale_test::posterior);
  CHECK(r.policy == "rules");
  REQUIRE(r.rankings.size() == 3);
  CHECK(r.rankings[0].order == std::vector<std::size_t>{1, 2, 0});
  CHECK(r.rankings[1].order == std::vector<std::size_t>{0, 2, 1});  // ties keep their order
  CHECK(r.rankings[2].criterion == "posterior");
  CHECK(r.rankings[2].order == std::vector<std::size_t>{1, 2, 0});  // largest first
  REQUIRE(r.violations.size() == 2);
  CHECK(r.violations[0].candidate == 1);
  CHECK(r.violations[0].kind == "forbidden edge");
  CHECK(r.violations[1].candidate == 2);
  CHECK(r.violations[1].edge == "M");
  REQUIRE(r.rejected.size() == 2);
  CHECK(r.rejected[0].reason == "uses forbidden edge X");
  CHECK(r.rejected[0].extra_time == doctest::Approx(-10));
  CHECK(r.rejected[1].reason == "misses mandatory edges");
  CHECK(r.text.empty());  // the data carries no text
}

TEST_CASE("rationale text: the paper's shape, the posterior read largest first") {
  const decision::DecisionContext ctx = rationale_test::context();
  const decision::Rationale r =
      decision::explain(ctx, 0, "rules", "no forbidden edge", rationale_test::posterior);
  CHECK(r.text ==
        "Vehicle v is approaching junction J (priority) with target edge T. Total time: path2 < "
        "path3 < path1. Traffic light count: path1 = path3 < path2. Error edges: X. Mandatory "
        "path: M. Posterior: path2 > path3 > path1. Taking all factors into consideration, path1 "
        "is selected (no forbidden edge, expected 100.0 s); path2 uses forbidden edge X; path3 "
        "misses mandatory edges.");
}

TEST_CASE("rationale: another chosen candidate, the criteria in their order, no error edges") {
  const decision::DecisionContext ctx = rationale_test::context();
  const decision::Rationale r =
      decision::explain(ctx, 1, "argmin", "least expected time", rationale_test::posterior);
  REQUIRE(r.rejected.size() == 2);
  CHECK(r.rejected[0].candidate == 0);
  CHECK(r.rejected[0].extra_time == doctest::Approx(10));
  CHECK(r.rejected[0].extra_lights == -1);
  CHECK(r.rejected[0].reason == "10.0 s slower");  // path2's forbidden edge does not count here
  CHECK(r.rejected[1].candidate == 2);
  CHECK(r.text.find("path2 is selected (least expected time, expected 90.0 s); path1 10.0 s "
                    "slower; path3 misses mandatory edges.") != std::string::npos);
  // Slower and with more lights: the time decides; no forbidden edge anywhere: "none".
  decision::DecisionContext plain;
  plain.vehicle = "w";
  plain.next_junction = {"K", "", false};
  plain.candidates = {rationale_test::candidate(50, 1, {}, {}),
                      rationale_test::candidate(55, 2, {}, {})};
  const decision::Rationale p = decision::explain(plain, 0, "argmin", "why");
  CHECK(p.rejected[0].reason == "5.0 s slower");
  CHECK(p.text.find("junction K with target") != std::string::npos);  // no empty "()"
  CHECK(p.text.find("Error edges: none.") != std::string::npos);
}

TEST_CASE("rationale text: built from the data alone") {
  const decision::DecisionContext ctx = rationale_test::context();
  decision::Rationale r = decision::rationale_data(ctx, 0, "rules", rationale_test::posterior);
  r.rejected[1].reason = "is scenic";
  r.rankings.pop_back();  // no posterior ranking: no posterior sentence
  const std::string text = decision::rationale_text(ctx, r, 0, "why");
  CHECK(text.find("path3 is scenic.") != std::string::npos);
  CHECK(text.find("Posterior") == std::string::npos);
}

TEST_CASE("rationale data: a posterior ranks only when given; reasons by criterion") {
  decision::DecisionContext ctx;
  ctx.vehicle = "v";
  ctx.candidates = {
      rationale_test::candidate(50, 1, {}, {}), rationale_test::candidate(55, 1, {}, {}),
      rationale_test::candidate(50, 2, {}, {}), rationale_test::candidate(50, 1, {}, {})};
  const decision::Rationale plain = decision::rationale_data(ctx, 0, "argmin");
  CHECK(plain.rankings.size() == 2);  // no posterior given
  REQUIRE(plain.rejected.size() == 3);
  CHECK(plain.rejected[0].reason == "5.0 s slower");
  CHECK(plain.rejected[1].reason == "1 more traffic lights");
  CHECK(plain.rejected[2].reason == "tie, broken by order");
  const std::vector<double> posterior = {0.4, 0.1, 0.1, 0.4 - 1e-3};
  const decision::Rationale scored = decision::rationale_data(ctx, 0, "llm", posterior);
  REQUIRE(scored.rankings.size() == 3);
  CHECK(scored.rankings[2].order == std::vector<std::size_t>{0, 3, 1, 2});
  CHECK(scored.rejected[2].reason == "lower posterior");
}

}  // namespace rationale_test
