// navigate::DecisionOutcomes against a whole-trace oracle on random vehicle traces, and its cases
// one by one.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "dynroute/navigate/decision_outcomes.hpp"

namespace outcomes_test {

using namespace dynroute;
using navigate::DecisionOutcome;
using navigate::DecisionOutcomes;
using navigate::OutcomeStatus;

// What happens to the vehicles in one step: their edges (invalid: between edges), then
// arrivals, removals and decisions, in that order (as a simulator loop feeds them).
struct Decided {
  std::string vehicle;
  NodeId from, target, destination;
  double expected = 0;
};
struct Step {
  double time = 0;
  std::vector<std::pair<std::string, NodeId>> seen;
  std::vector<std::string> arrived, vanished;
  std::vector<Decided> decided;
};

// Keeps what a DecisionRecord points at alive.
struct Record {
  decision::DecisionContext context;
  decision::Decision decision;
  navigate::DecisionRecord record;
  Record(const Decided& d, double time)
      : context(make_context(d)), record{d.vehicle, time, context,      decision,
                                         true,      1.0,  d.destination} {}
  static decision::DecisionContext make_context(const Decided& d) {
    decision::DecisionContext c;
    c.vehicle = d.vehicle;
    decision::Candidate chosen;
    chosen.nodes = {d.from, NodeId(99), d.target};
    chosen.expected_time = d.expected;
    c.candidates.push_back(chosen);
    return c;
  }
};

std::vector<DecisionOutcome> feed(DecisionOutcomes& outcomes, const std::vector<Step>& steps,
                                  double end) {
  std::vector<DecisionOutcome> all;
  for (const Step& s : steps) {
    for (const auto& [vehicle, edge] : s.seen) outcomes.seen(vehicle, edge, s.time);
    for (const std::string& v : s.arrived) outcomes.arrived(v, s.time);
    for (const std::string& v : s.vanished) outcomes.vanished(v, s.time);
    for (const Decided& d : s.decided) outcomes.expect(Record(d, s.time).record);
    outcomes.end_step(s.time);
    for (DecisionOutcome& o : outcomes.take()) all.push_back(std::move(o));
  }
  outcomes.finish(end);
  for (DecisionOutcome& o : outcomes.take()) all.push_back(std::move(o));
  return all;
}

// The oracle: each decision's outcome read off the whole trace after it.
DecisionOutcome oracle_one(const std::vector<Step>& steps, std::size_t at, const Decided& d,
                           double end) {
  DecisionOutcome o;
  o.vehicle = d.vehicle;
  o.target = d.target;
  o.decided_at = steps[at].time;
  o.expected_s = d.expected;
  o.applied = true;
  std::optional<NodeId> last;
  bool been = false;
  const auto done = [&](double t, OutcomeStatus s) {
    o.resolved_at = t;
    o.status = s;
    if (s == OutcomeStatus::reached && std::isnan(o.left_at)) o.left_at = t;
    return o;
  };
  for (std::size_t i = at + 1; i < steps.size(); ++i) {
    const Step& s = steps[i];
    const auto named = [&](const auto& list) {
      return std::find(list.begin(), list.end(), d.vehicle) != list.end();
    };
    bool seen = false;
    for (const auto& [vehicle, edge] : s.seen) {
      if (vehicle != d.vehicle) continue;
      seen = true;
      if (std::isnan(o.left_at) && edge != d.from) o.left_at = s.time;
      if (been && edge != d.target) return done(s.time, OutcomeStatus::reached);
      been = been || edge == d.target;
      last = edge;
    }
    for (const std::string& v : s.arrived) {
      if (v != d.vehicle) continue;
      const bool on = (last && *last == d.target) || d.target == d.destination;
      return done(s.time, on ? OutcomeStatus::reached : OutcomeStatus::arrived);
    }
    for (const std::string& v : s.vanished) {
      if (v == d.vehicle) return done(s.time, OutcomeStatus::vanished);
    }
    for (const Decided& later : s.decided) {
      if (later.vehicle == d.vehicle) return done(s.time, OutcomeStatus::superseded);
    }
    // Gone without a word (removed): not seen, neither arrived nor vanished.
    if (!seen && !named(s.arrived) && !named(s.vanished))
      return done(s.time, OutcomeStatus::vanished);
  }
  return done(end, OutcomeStatus::unfinished);
}

// A random trace: a few vehicles wandering over edges 0..5, deciding, arriving, vanishing, or
// removed (no longer seen from the next step on, with no event).
std::vector<Step> random_trace(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> edge(-1, 5), pct(0, 99);
  const std::vector<std::string> names = {"a", "b", "c"};
  std::vector<bool> gone(names.size(), false);
  std::vector<Step> steps;
  for (int t = 0; t < 40; ++t) {
    Step s;
    s.time = t * 0.5;
    for (std::size_t v = 0; v < names.size(); ++v) {
      if (gone[v]) continue;
      const int e = edge(rng);
      s.seen.emplace_back(names[v], e < 0 ? NodeId::invalid() : NodeId(std::uint32_t(e)));
      const int roll = pct(rng);
      if (roll < 3) {
        s.arrived.push_back(names[v]);
        gone[v] = true;
      } else if (roll < 4) {
        gone[v] = true;  // removed
      } else if (roll < 5) {
        s.vanished.push_back(names[v]);
        gone[v] = true;
      } else if (roll < 20) {
        const auto pick = [&] { return NodeId(std::uint32_t(pct(rng) % 6)); };
        s.decided.push_back({names[v], pick(), pick(), pick(), double(pct(rng))});
      }
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

void check_same(const DecisionOutcome& got, const DecisionOutcome& want) {
  CHECK(got.vehicle == want.vehicle);
  CHECK(got.target == want.target);
  CHECK(got.status == want.status);
  CHECK(got.decided_at == want.decided_at);
  CHECK(got.resolved_at == want.resolved_at);
  CHECK(got.expected_s == want.expected_s);
  CHECK(std::isnan(got.left_at) == std::isnan(want.left_at));
  if (!std::isnan(want.left_at)) CHECK(got.left_at == want.left_at);
}

TEST_CASE("DecisionOutcomes: every decision's outcome as the whole trace says, 300 random traces") {
  std::size_t by_status[navigate::outcome_status_count] = {};
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Step> steps = random_trace(rng);
    DecisionOutcomes outcomes;
    std::vector<DecisionOutcome> got = feed(outcomes, steps, 100);
    std::vector<DecisionOutcome> want;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      for (const Decided& d : steps[i].decided) want.push_back(oracle_one(steps, i, d, 100));
    }
    REQUIRE(got.size() == want.size());
    // got is in resolution order; each decision's number is its place in want.
    for (const DecisionOutcome& o : got) {
      REQUIRE(o.decision < want.size());
      check_same(o, want[o.decision]);
      ++by_status[static_cast<std::size_t>(o.status)];
    }
    CHECK(outcomes.watched() == 0);
  }
  for (std::size_t s = 0; s < navigate::outcome_status_count; ++s) {
    INFO(navigate::status_name(static_cast<OutcomeStatus>(s)));
    CHECK(by_status[s] > 0);  // the traces exercise every status
  }
}

TEST_CASE("DecisionOutcomes: a vehicle that drives through its target") {
  DecisionOutcomes outcomes;
  const Decided d{"v", NodeId(0), NodeId(2), NodeId(4), 7.5};
  outcomes.expect(Record(d, 10).record);
  outcomes.seen("v", NodeId(0), 11);
  outcomes.seen("v", NodeId::invalid(), 12);  // in the junction: it left its edge
  outcomes.seen("v", NodeId(1), 13);
  outcomes.seen("v", NodeId(2), 16);
  outcomes.seen("v", NodeId(2), 19);
  CHECK(outcomes.take().empty());
  outcomes.seen("other", NodeId(3), 21);  // not watched: nothing
  outcomes.seen("v", NodeId(3), 21);
  const std::vector<DecisionOutcome> got = outcomes.take();
  REQUIRE(got.size() == 1);
  CHECK(got[0].status == OutcomeStatus::reached);
  CHECK(got[0].left_at == 12);
  CHECK(got[0].realised_s() == 11);
  CHECK(got[0].travel_s() == 9);
  REQUIRE(outcomes.summary().errors_s.size() == 1);
  CHECK(outcomes.summary().errors_s[0] == doctest::Approx(9 - 7.5));
  CHECK(outcomes.summary().by_status[0] == 1);
}

TEST_CASE("DecisionOutcomes: arriving on the target, or elsewhere") {
  DecisionOutcomes outcomes;
  outcomes.expect(Record({"on", NodeId(0), NodeId(2), NodeId(5), 1}, 0).record);
  outcomes.expect(Record({"dest", NodeId(0), NodeId(5), NodeId(5), 1}, 0).record);
  outcomes.expect(Record({"off", NodeId(0), NodeId(2), NodeId(5), 1}, 0).record);
  outcomes.seen("on", NodeId(2), 1);
  outcomes.seen("off", NodeId(3), 1);
  outcomes.arrived("on", 2);
  outcomes.arrived("dest", 2);  // never seen on its (short) last edge: reached all the same
  outcomes.arrived("off", 2);
  const std::vector<DecisionOutcome> got = outcomes.take();
  REQUIRE(got.size() == 3);
  CHECK(got[0].status == OutcomeStatus::reached);
  CHECK(got[1].status == OutcomeStatus::reached);
  CHECK(got[1].left_at == 2);  // it never showed off its edge: it left within the last step
  CHECK(got[2].status == OutcomeStatus::arrived);
}

TEST_CASE("DecisionOutcomes: superseded, vanished, unfinished in decision order") {
  DecisionOutcomes outcomes;
  outcomes.expect(Record({"v", NodeId(0), NodeId(2), NodeId(5), 1}, 0).record);
  outcomes.expect(Record({"w", NodeId(0), NodeId(2), NodeId(5), 1}, 0).record);
  outcomes.expect(Record({"x", NodeId(0), NodeId(2), NodeId(5), 1}, 1).record);
  outcomes.expect(Record({"v", NodeId(1), NodeId(2), NodeId(5), 1}, 3).record);
  outcomes.vanished("x", 4);
  outcomes.finish(9);
  const std::vector<DecisionOutcome> got = outcomes.take();
  REQUIRE(got.size() == 4);
  CHECK(got[0].status == OutcomeStatus::superseded);
  CHECK(got[0].resolved_at == 3);
  CHECK(got[1].status == OutcomeStatus::vanished);
  CHECK(got[2].status == OutcomeStatus::unfinished);  // w, decision 1
  CHECK(got[2].decision == 1);
  CHECK(got[3].status == OutcomeStatus::unfinished);  // v's second, decision 3
  CHECK(got[3].decision == 3);
  CHECK(outcomes.watched() == 0);
}

TEST_CASE("DecisionOutcomes: a vehicle no longer seen at a step's end has vanished") {
  DecisionOutcomes outcomes;
  outcomes.expect(Record({"kept", NodeId(0), NodeId(2), NodeId(5), 1}, 1).record);
  outcomes.expect(Record({"removed", NodeId(0), NodeId(2), NodeId(5), 1}, 1).record);
  outcomes.end_step(1);  // both decided in this step: both there
  outcomes.seen("kept", NodeId(0), 2);
  outcomes.end_step(2);
  const std::vector<DecisionOutcome> got = outcomes.take();
  REQUIRE(got.size() == 1);
  CHECK(got[0].vehicle == "removed");
  CHECK(got[0].status == OutcomeStatus::vanished);
  CHECK(got[0].resolved_at == 2);
  CHECK(outcomes.watched() == 1);
}

TEST_CASE("DecisionOutcomes: a clock that runs back is refused, naming both times") {
  DecisionOutcomes outcomes;
  outcomes.seen("v", NodeId(0), 5);
  CHECK_THROWS_WITH_AS(outcomes.seen("v", NodeId(0), 4.5),
                       doctest::Contains("4.500000 s runs back from 5.000000 s"), InvalidArgument);
}

}  // namespace outcomes_test
