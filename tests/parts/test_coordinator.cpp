// navigate::Coordinator (off: nothing happens) and LedgerCoordinator (on: bookings, load delays)
// on the diamond (tests/support/small_nets.hpp).
#include <doctest/doctest.h>

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/navigate/coordinator.hpp"
#include "dynroute/traffic/capacity.hpp"
#include "support/small_nets.hpp"

namespace coordinator_test {

using namespace dynroute;

struct Diamond {
  road::RoadNetwork net = io::parse_sumo_net(testing::diamond_net, "diamond.net.xml");
  road::TurnGraph tg = road::build_turn_graph(net);
  traffic::TravelTimeModel times{net, tg};
  navigate::RouteTiming timing{net, tg, times, 90};
  std::vector<NodeId> route(std::initializer_list<const char*> edges) const {
    std::vector<NodeId> out;
    for (const char* e : edges) out.push_back(tg.node_of(net, e));
    return out;
  }
  std::unique_ptr<navigate::Coordinator> make(bool enabled) const {
    navigate::CoordinationOptions o;
    o.enabled = enabled;
    return navigate::make_coordinator(net, tg, o, timing);
  }
};

TEST_CASE("coordinator off: nothing is booked, nothing delayed") {
  const Diamond d;
  const auto off = d.make(false);
  CHECK(dynamic_cast<navigate::LedgerCoordinator*>(off.get()) == nullptr);
  navigate::Booking b;
  off->book(b, d.route({"in", "n1", "n2", "out"}), 0);
  off->restore(b);
  CHECK_FALSE(b.held);
  CHECK(off->ledger().total() == 0);
  std::vector<decision::Candidate> cands(1);
  cands[0].nodes = d.route({"in", "n1"});
  cands[0].expected_time = 10;
  off->add_load_delays(cands, {{5.0}});
  CHECK(cands[0].expected_time == 10);
  CHECK(cands[0].coordination_delay == 0);
  NodeArray<double> delay(d.tg.graph.num_nodes(), 0.0);
  off->snapshot(0, delay);
  for (std::uint32_t v = 0; v < delay.size(); ++v) CHECK(delay[NodeId(v)] == 0);
}

TEST_CASE("coordinator on: a booking holds one entry per later edge, timed by the route") {
  const Diamond d;
  const auto on = d.make(true);
  REQUIRE(dynamic_cast<navigate::LedgerCoordinator*>(on.get()) != nullptr);
  const auto north = d.route({"in", "n1", "n2", "out"});
  navigate::Booking b;
  on->book(b, north, 0);
  CHECK(b.held);
  CHECK(on->ledger().total() == 3);
  const auto entries = d.timing.timeline(north, 0).entries;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    CHECK(on->ledger().load(north[i + 1], on->ledger().bucket_of(entries[i])) == 1);
  }
  on->withdraw(b);
  CHECK(on->ledger().total() == 0);
  on->restore(b);
  on->restore(b);  // held already: nothing more
  CHECK(on->ledger().total() == 3);
  on->pass(b, north[2]);  // the vehicle is on n2: n1's entry is behind it
  CHECK(on->ledger().total() == 2);
  on->book(b, north, 0);  // a new booking replaces the old one
  CHECK(on->ledger().total() == 3);
  // Booked from 600 s on: the entries fall in the buckets of their own times.
  navigate::Booking late;
  on->book(late, north, 600);
  const auto late_entries = d.timing.timeline(north, 600).entries;
  CHECK(on->ledger().load(north[1], on->ledger().bucket_of(late_entries[0])) == 1);
  CHECK(on->ledger().bucket_of(late_entries[0]) >= 10);
  CHECK(on->ledger().load(north[1], 0) == 1);  // b's entry only
}

TEST_CASE("coordinator on: load delays at each candidate's entries, and the search snapshot") {
  const Diamond d;
  const auto on = d.make(true);
  const auto north = d.route({"in", "n1", "n2", "out"});
  std::vector<navigate::Booking> others(20);
  for (auto& b : others) on->book(b, north, 0);
  const auto entries = d.timing.timeline(north, 0).entries;
  double expected = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    expected += on->ledger().delay_at(north[i + 1], entries[i]);
  }
  REQUIRE(expected > 0);
  std::vector<decision::Candidate> cands(1);
  cands[0].nodes = north;
  cands[0].expected_time = 100;
  cands[0].time_samples = {90, 110};
  on->add_load_delays(cands, {entries});
  CHECK(cands[0].coordination_delay == doctest::Approx(expected));
  CHECK(cands[0].expected_time == doctest::Approx(100 + expected));
  CHECK(cands[0].time_samples[1] == doctest::Approx(110 + expected));
  NodeArray<double> delay(d.tg.graph.num_nodes(), 0.0);
  on->snapshot(0, delay);
  CHECK(delay[north[1]] == doctest::Approx(on->ledger().peak_delay(north[1], 0, 300)));
  CHECK(delay[north[1]] > 0);
  CHECK(delay[d.route({"s1"})[0]] == 0);
  // A busy edge: the same bookings cost more on top of an observed flow.
  on->observe(north[1], {.mean_speed = 10, .vehicles = 5, .travel_time = -1, .entered = 30}, 30);
  NodeArray<double> busy(d.tg.graph.num_nodes(), 0.0);
  on->snapshot(0, busy);
  CHECK(busy[north[1]] > delay[north[1]]);
}

TEST_CASE("coordinator on: the background is the observed inflow less the booked entries seen") {
  const Diamond d;
  const auto on = d.make(true);
  const auto north = d.route({"in", "n1", "n2", "out"});
  const NodeId n1 = north[1];
  // A ledger told the background directly, to read the coordinator's back through delay().
  navigate::OccupancyLedger told(traffic::discharge_capacities(d.net, d.tg));
  const auto told_delay = [&](double rate) {
    told.set_background(n1, rate);
    return told.delay(n1, 10);
  };
  const auto delay = [&] { return on->ledger().delay(n1, 10); };
  std::vector<navigate::Booking> cars(8);
  for (auto& b : cars) on->book(b, north, 0);
  for (std::size_t i = 0; i < 5; ++i) on->pass(cars[i], n1);  // five booked cars entered n1
  on->withdraw(cars[5]);
  on->pass(cars[5], n1);  // a car deciding (its booking out of the ledger) still enters
  const traffic::EdgeObservation seen{
      .mean_speed = 10, .vehicles = 5, .travel_time = -1, .entered = 30};
  on->observe(n1, seen, 30);
  CHECK(delay() == doctest::Approx(told_delay((30.0 - 6) / 30)).epsilon(1e-12));
  on->observe(n1, seen, 30);  // nothing noted since: all 30 are background
  CHECK(delay() == doctest::Approx(told_delay(1.0)).epsilon(1e-12));
  for (std::size_t i = 0; i < 5; ++i) on->pass(cars[i], north[2]);  // on n2: n1 noted once only
  for (std::size_t i = 6; i < 8; ++i) on->pass(cars[i], n1);
  on->observe(n1, {.mean_speed = 10, .vehicles = 5, .travel_time = -1, .entered = 1}, 60);
  // More booked entries than the simulator counted: no background, and no throw.
  CHECK(delay() == doctest::Approx(told_delay(0.0)).epsilon(1e-12));
  on->observe(n1, {.mean_speed = 10, .vehicles = 5, .travel_time = -1, .entered = 15}, 30);
  CHECK(delay() == doctest::Approx(told_delay(0.5)).epsilon(1e-12));
  navigate::Booking late;
  on->book(late, north, 60);
  on->pass(late, n1);
  on->observe(n1, {.mean_speed = 10, .vehicles = 5, .travel_time = -1, .entered = -1}, 30);
  CHECK(delay() == doctest::Approx(told_delay(0.5)).epsilon(1e-12));  // an unknown count keeps it
  on->observe(n1, seen, 30);
  CHECK(delay() == doctest::Approx(told_delay(1.0)).epsilon(1e-12));  // and forgets the entry
}

TEST_CASE("coordinator: bad options throw whether coordination is on or off") {
  const Diamond d;
  navigate::CoordinationOptions bad;
  bad.bucket = 0;
  CHECK_THROWS_AS(navigate::make_coordinator(d.net, d.tg, bad, d.timing), InvalidArgument);
  bad.enabled = true;
  CHECK_THROWS_AS(navigate::make_coordinator(d.net, d.tg, bad, d.timing), InvalidArgument);
}

}  // namespace coordinator_test
