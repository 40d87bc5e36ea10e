// The SUMO net reader and the turn graph on a small net written here, and the reader's bad-input
// matrix (every error names file:line and the value).
#include <doctest/doctest.h>

#include <string>

#include "dynroute/dynroute.hpp"
#include "dynroute/io/sumo_edgedata.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/io/sumo_routes.hpp"

namespace test_sumo_parse {

using namespace dynroute;
using namespace dynroute::road;

namespace {

// J0 --E0--> J1 (signalised) --E1--> J2, plus E2 back from J2 to J0. E1's lane 0 is a bus lane.
// The turn E0 -> E1 crosses two internal lanes (an internal junction), 5 m then 3 m.
const std::string tiny_net = R"(<?xml version="1.0" encoding="UTF-8"?>
<net version="1.9">
    <edge id=":J1_0" function="internal">
        <lane id=":J1_0_0" index="0" speed="5.00" length="5.00" shape="0,0 1,1"/>
    </edge>
    <edge id=":J1_1" function="internal">
        <lane id=":J1_1_0" index="0" speed="3.00" length="3.00" shape="0,0 1,1"/>
    </edge>
    <edge id=":J1_2" function="internal">
        <lane id=":J1_2_0" index="0" speed="4.00" length="2.00" shape="0,0 1,1"/>
    </edge>
    <edge id="E0" from="J0" to="J1" priority="1" name="Main Street">
        <lane id="E0_0" index="0" speed="10.00" length="100.00" shape="0,0 100,0"/>
    </edge>
    <edge id="E1" from="J1" to="J2" priority="1">
        <lane id="E1_0" index="0" allow="bus" speed="20.00" length="200.00" shape="100,0 300,0"/>
        <lane id="E1_1" index="1" disallow="truck" speed="12.50" length="200.00" shape="100,0 300,0"/>
    </edge>
    <edge id="E2" from="J2" to="J0" priority="1">
        <lane id="E2_0" index="0" allow="pedestrian bicycle" speed="5.00" length="300.00" shape="300,0 0,0"/>
    </edge>
    <tlLogic id="J1" type="static" programID="0" offset="0">
        <phase duration="30" state="Gr"/>
        <phase duration="5"  state="yr"/>
        <phase duration="25" state="rG"/>
    </tlLogic>
    <junction id="J0" type="priority" x="0.00" y="0.00"/>
    <junction id="J1" type="traffic_light" x="100.00" y="0.00"/>
    <junction id=":J1_9_0" type="internal" x="101.00" y="0.00"/>
    <junction id="J2" type="dead_end" x="300.00" y="0.00"/>
    <connection from="E0" to="E1" fromLane="0" toLane="1" via=":J1_0_0" tl="J1" linkIndex="0" dir="s" state="O"/>
    <connection from="E0" to="E1" fromLane="0" toLane="0" via=":J1_2_0" tl="J1" linkIndex="1" dir="s" state="O"/>
    <connection from="E1" to="E2" fromLane="1" toLane="0" dir="t" state="M"/>
    <connection from=":J1_0" to="E1" fromLane="0" toLane="1" via=":J1_1_0" dir="s" state="M"/>
    <connection from=":J1_1" to="E1" fromLane="0" toLane="1" dir="s" state="M"/>
</net>
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  REQUIRE_MESSAGE(pos != std::string::npos, "test bug: '" << from << "' not in the net");
  return text.replace(pos, from.size(), to);
}

// One malformed input and the exact error it must give.
struct BadInput {
  std::string name;
  std::string text;
  std::string message;
};

// Every case must throw ParseError with exactly its message.
template <class Parse>
void expect_parse_errors(const std::vector<BadInput>& cases, const Parse& parse) {
  for (const BadInput& c : cases) {
    CAPTURE(c.name);
    CHECK_THROWS_WITH_AS(parse(c.text), c.message.c_str(), ParseError);
  }
}

}  // namespace

TEST_CASE("the reader keeps edges, lanes, classes, junctions, signals and via chains") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  CHECK(net.edges.size() == 3);      // internal edges skipped
  CHECK(net.junctions.size() == 3);  // internal junction skipped
  CHECK(net.lanes.size() == 4);
  CHECK(net.connections.size() == 3);
  CHECK(net.traffic_lights.size() == 1);

  const Edge& e0 = net.edges[net.edge("E0")];
  CHECK(e0.name == "Main Street");
  CHECK(net.junctions[e0.from].id == "J0");
  CHECK(net.junctions[e0.to].type == "traffic_light");
  CHECK(net.junctions[net.junction("J1")].x == 100.0);

  const EdgeId e1 = net.edge("E1");
  CHECK(net.lane(e1, 0).allowed == vehicle_class_bit("bus"));
  CHECK((net.lane(e1, 1).allowed & passenger) != 0);
  CHECK((net.lane(e1, 1).allowed & vehicle_class_bit("truck")) == 0);
  CHECK(net.edge_speed(e1, passenger) == 12.5);  // the faster bus lane does not count for cars
  CHECK_FALSE(net.edge_allows(net.edge("E2"), passenger));

  const TrafficLight& tl = net.traffic_lights[TrafficLightId(0)];
  CHECK(tl.cycle == 60.0);
  CHECK(tl.green == std::vector<double>{30.0, 25.0});
  REQUIRE(tl.phases.size() == 3);
  CHECK(tl.phases[1].duration == 5.0);
  CHECK(tl.phases[1].state == "yr");
  // The fixed-time plan: link 0 green in [0, 30), link 1 in [35, 60), every 60 s.
  CHECK(tl.green_at(0, 0.0));
  CHECK(tl.green_at(0, 29.9));
  CHECK_FALSE(tl.green_at(0, 30.0));  // yellow
  CHECK_FALSE(tl.green_at(1, 34.9));
  CHECK(tl.green_at(1, 35.0));
  CHECK(tl.green_at(0, 120.5));  // two cycles on
  CHECK(tl.wait_for_green(0, 10.0) == 0.0);
  CHECK(tl.wait_for_green(0, 31.0) == doctest::Approx(29.0));
  CHECK(tl.wait_for_green(1, 0.0) == doctest::Approx(35.0));
  CHECK(tl.wait_for_green(1, 59.0) == 0.0);
  // With an offset of 10 s the program is 10 s further on at every time.
  const RoadNetwork shifted =
      io::parse_sumo_net(replace(tiny_net, "offset=\"0\"", "offset=\"10\""), "tiny.net.xml");
  const TrafficLight& later = shifted.traffic_lights[TrafficLightId(0)];
  CHECK(later.offset == 10.0);
  CHECK_FALSE(later.green_at(0, 25.0));  // 35 s into the program: link 1's turn
  CHECK(later.green_at(1, 25.0));
  CHECK(later.wait_for_green(0, 25.0) == doctest::Approx(25.0));

  const Connection& straight = net.connections[ConnectionId(0)];
  CHECK(straight.via_length == doctest::Approx(8.0));  // 5 m + 3 m through the internal junction
  CHECK(straight.via_time == doctest::Approx(5.0 / 5.0 + 3.0 / 3.0));
  CHECK(straight.traffic_light == TrafficLightId(0));
  CHECK(straight.link_index == 0);
  CHECK(straight.direction == 's');
  const Connection& uturn = net.connections[ConnectionId(2)];
  CHECK(uturn.via_length == 0.0);
  CHECK_FALSE(uturn.traffic_light.valid());
}

TEST_CASE("the turn graph has car edges as nodes and permitted car turns as arcs") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const TurnGraph tg = build_turn_graph(net);
  CHECK(tg.graph.num_nodes() == 2);   // E2 admits no cars
  REQUIRE(tg.graph.num_arcs() == 1);  // E0 -> E1 (the bus-lane connection is not a car turn)
  const ArcId a(0);
  CHECK(tg.sumo_id(net, tg.graph.tail(a)) == "E0");
  CHECK(tg.sumo_id(net, tg.graph.head(a)) == "E1");
  CHECK(tg.connection[a] == ConnectionId(0));
  const auto t = free_flow_times(net, tg);
  CHECK(t[a] == doctest::Approx(2.0 + 200.0 / 12.5));
  CHECK(turn_lengths(net, tg)[a] == doctest::Approx(208.0));

  // Buses may use both lanes; the faster connection (the bus lane's, 2 m at 4 m/s) represents the
  // turn.
  const TurnGraph bus = build_turn_graph(net, vehicle_class_bit("bus"));
  REQUIRE(bus.graph.num_arcs() == 1);
  CHECK(bus.connection[ArcId(0)] == ConnectionId(1));

  CHECK_THROWS_WITH_AS(tg.node_of(net, "nope"), "unknown edge id 'nope'", UnknownId);
  CHECK_THROWS_WITH_AS(tg.node_of(net, "E2"),
                       "edge 'E2' has no lane that admits the vehicle class of this turn graph",
                       InvalidArgument);
  CHECK(tg.route(net, {tg.node_of(net, "E0"), tg.node_of(net, "E1")}) ==
        std::vector<std::string>{"E0", "E1"});
}

TEST_CASE("A* with the straight-line bound equals Dijkstra on the tiny net") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const TurnGraph tg = build_turn_graph(net);
  const auto w = free_flow_times(net, tg);
  const StraightLineHeuristic h(net, tg, w);
  CHECK(h.ratio() > 0);
  AStar<StaticDigraph, double> astar(tg.graph);
  const auto p = astar.shortest_path(w, h.to(NodeId(1)), NodeId(0), NodeId(1));
  REQUIRE(p);
  CHECK(p->cost == doctest::Approx(w[ArcId(0)]));
}

TEST_CASE("bad-input matrix for the SUMO reader") {
  const std::vector<BadInput> cases = {
      {"malformed XML",
       replace(tiny_net, "<junction id=\"J0\" type=\"priority\" x=\"0.00\" y=\"0.00\"/>",
               "<junction id=\"J0\" type=\"priority\" x=\"0.00\" y=\"0.00\">"),
       "n.xml:36: malformed XML: Start-end tags mismatch"},
      {"not a net", "<routes>\n</routes>\n",
       "n.xml:1: not a SUMO network: the root element is <routes>, expected <net>"},
      {"unknown vehicle class", replace(tiny_net, "allow=\"bus\"", "allow=\"bus hovercraft\""),
       "n.xml:16: unknown vehicle class 'hovercraft' in allow=\"bus hovercraft\""},
      {"missing lane length",
       replace(tiny_net, "speed=\"10.00\" length=\"100.00\"", "speed=\"10.00\""),
       "n.xml:13: <lane> lacks the attribute 'length'"},
      {"bad number", replace(tiny_net, "length=\"100.00\"", "length=\"1o0\""),
       "n.xml:13: <lane> attribute length='1o0' is not a finite number"},
      {"NaN speed", replace(tiny_net, "speed=\"10.00\"", "speed=\"nan\""),
       "n.xml:13: <lane> attribute speed='nan' is not a finite number"},
      // Found by fuzzing: from_chars takes "inf", which used to surface as a NaN weight later.
      {"infinite speed", replace(tiny_net, "speed=\"10.00\"", "speed=\"inf\""),
       "n.xml:13: <lane> attribute speed='inf' is not a finite number"},
      // Found by fuzzing: internal lanes were not range-checked and gave negative turn weights.
      {"negative internal length",
       replace(tiny_net, "speed=\"5.00\" length=\"5.00\"", "speed=\"5.00\" length=\"-40\""),
       "n.xml:4: lane ':J1_0_0' has length -40 and speed 5; need 0 <= length <= 1e9 "
       "m, speed > 0 and length / speed <= 1e9 s"},
      // Found by fuzzing (tests/fuzz/corpus/sumo_net/crash_lane_time_overflows): finite values
      // whose quotient overflows gave an infinite turn time.
      {"lane time overflows",
       replace(tiny_net, "speed=\"10.00\" length=\"100.00\"", "speed=\"1e-300\" length=\"1e308\""),
       "n.xml:13: lane 'E0_0' has length 1e+308 and speed 1e-300; need 0 <= length <= 1e9 m, "
       "speed > 0 and length / speed <= 1e9 s"},
      {"lane far too long", replace(tiny_net, "length=\"100.00\"", "length=\"2e9\""),
       "n.xml:13: lane 'E0_0' has length 2e+09 and speed 10; need 0 <= length "
       "<= 1e9 m, speed > 0 and length / speed <= 1e9 s"},
      {"bad priority", replace(tiny_net, "priority=\"1\" name", "priority=\"high\" name"),
       "n.xml:12: <edge> attribute priority='high' is not an integer"},
      {"bad lane index", replace(tiny_net, "id=\"E0_0\" index=\"0\"", "id=\"E0_0\" index=\"-1\""),
       "n.xml:13: <lane> attribute index='-1' is not an integer"},
      {"negative length", replace(tiny_net, "length=\"100.00\"", "length=\"-4\""),
       "n.xml:13: lane 'E0_0' has length -4 and speed 10; need 0 <= length <= 1e9 m, "
       "speed > 0 and length / speed <= 1e9 s"},
      {"unknown junction", replace(tiny_net, "from=\"J0\" to=\"J1\"", "from=\"J7\" to=\"J1\""),
       "n.xml:12: edge 'E0' names unknown junction 'J7'"},
      {"unknown edge in connection",
       replace(tiny_net, "<connection from=\"E1\" to=\"E2\"", "<connection from=\"E9\" to=\"E2\""),
       "n.xml:33: connection names unknown edge 'E9'"},
      {"lane past the edge",
       replace(tiny_net, "from=\"E1\" to=\"E2\" fromLane=\"1\"",
               "from=\"E1\" to=\"E2\" fromLane=\"4\""),
       "n.xml:33: connection names lane 4 of edge 'E1', which has 2 lanes"},
      {"unknown traffic light",
       replace(tiny_net, "tl=\"J1\" linkIndex=\"0\"", "tl=\"J5\" linkIndex=\"0\""),
       "n.xml:31: connection names unknown traffic light 'J5'"},
      {"link index past the program",
       replace(tiny_net, "tl=\"J1\" linkIndex=\"1\"", "tl=\"J1\" linkIndex=\"2\""),
       "n.xml:32: linkIndex 2 is past the 2 links of traffic light 'J1'"},
      {"unknown via lane", replace(tiny_net, "via=\":J1_2_0\"", "via=\":J1_8_0\""),
       "n.xml:32: connection's via names unknown internal lane ':J1_8_0'"},
      {"duplicate edge", replace(tiny_net, "<edge id=\"E2\"", "<edge id=\"E1\""),
       "n.xml:19: edge id 'E1' appears twice"},
      {"phase of wrong width", replace(tiny_net, "state=\"yr\"", "state=\"yrr\""),
       "n.xml:24: phase state 'yrr' has 3 links; the first phase of traffic light 'J1' has 2"},
  };
  expect_parse_errors(cases, [](const std::string& text) { io::parse_sumo_net(text, "n.xml"); });
  CHECK_THROWS_WITH_AS(io::read_sumo_net("/nonexistent/a.net.xml"),
                       "/nonexistent/a.net.xml: cannot open file", ParseError);
}

namespace {

// Two intervals of edgeData on the tiny net, as SUMO writes them (internal edges included).
const std::string tiny_edgedata = R"(<?xml version="1.0" encoding="UTF-8"?>
<meandata>
    <interval begin="0.00" end="30.00" id="tt">
        <edge id=":J1_0" sampledSeconds="0.00" entered="0" left="0"/>
        <edge id="E0" sampledSeconds="12.50" traveltime="11.20" density="3.10" waitingTime="1.50" speed="8.93" entered="2" left="1"/>
        <edge id="E1" sampledSeconds="0.00" departed="0" entered="0" left="0"/>
    </interval>
    <interval begin="30.00" end="60.00" id="tt">
        <edge id="E1" sampledSeconds="40.00" traveltime="95.00" speed="2.11" entered="0" left="0"/>
    </interval>
</meandata>
)";

}  // namespace

TEST_CASE("the edgeData reader keeps each interval's measured edges") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const io::EdgeDataSeries s = io::parse_sumo_edgedata(tiny_edgedata, "e.xml", net);
  CHECK(s.id == "tt");
  REQUIRE(s.intervals.size() == 2);
  CHECK(s.intervals[0].begin == 0.0);
  CHECK(s.intervals[0].end == 30.0);
  REQUIRE(s.intervals[0].edges.size() == 2);  // the internal edge is skipped
  const io::EdgeDataRecord& e0 = s.intervals[0].edges[0];
  CHECK(e0.edge == net.edge("E0"));
  CHECK(e0.travel_time == 11.2);
  CHECK(e0.speed == 8.93);
  CHECK(e0.density == 3.1);
  CHECK(e0.waiting_time == 1.5);
  CHECK(e0.sampled_seconds == 12.5);
  CHECK(e0.entered == 2);
  CHECK(e0.left == 1);
  const io::EdgeDataRecord& empty = s.intervals[0].edges[1];
  CHECK(empty.edge == net.edge("E1"));
  CHECK(empty.travel_time == -1.0);  // no vehicle: SUMO writes no travel time
  CHECK(empty.speed == -1.0);
  CHECK(s.intervals[1].edges[0].travel_time == 95.0);
  CHECK(s.intervals[1].edges[0].entered == 0);
}

TEST_CASE("bad-input matrix for the edgeData reader") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const std::vector<BadInput> cases = {
      {"malformed XML",
       replace(tiny_edgedata, "</interval>\n    <interval", "</intervl>\n<interval"),
       "e.xml:7: malformed XML: Start-end tags mismatch"},
      {"not edgeData", "<net>\n</net>\n",
       "e.xml:1: not a SUMO edgeData file: the root element is <net>, expected <meandata>"},
      {"unknown edge", replace(tiny_edgedata, "<edge id=\"E0\"", "<edge id=\"E7\""),
       "e.xml:5: edge 'E7' is not in the network tiny.net.xml"},
      {"edge twice",
       replace(tiny_edgedata, "<edge id=\"E1\" sampledSeconds=\"0.00\"",
               "<edge id=\"E0\" sampledSeconds=\"0.00\""),
       "e.xml:6: edge 'E0' appears twice in one interval"},
      {"negative travel time", replace(tiny_edgedata, "traveltime=\"11.20\"", "traveltime=\"-3\""),
       "e.xml:5: <edge> attribute traveltime='-3' is negative"},
      {"infinite speed", replace(tiny_edgedata, "speed=\"8.93\"", "speed=\"inf\""),
       "e.xml:5: <edge> attribute speed='inf' is not a finite number"},
      {"fractional count", replace(tiny_edgedata, "entered=\"2\"", "entered=\"2.5\""),
       "e.xml:5: <edge> attribute entered='2.5' is not an integer"},
      {"missing end", replace(tiny_edgedata, " end=\"30.00\"", ""),
       "e.xml:3: <interval> lacks the attribute 'end'"},
      {"reversed interval",
       replace(tiny_edgedata, "begin=\"30.00\" end=\"60.00\"", "begin=\"30.00\" end=\"20.00\""),
       "e.xml:8: interval [30.00, 20.00) is empty or reversed"},
      {"overlap",
       replace(tiny_edgedata, "begin=\"30.00\" end=\"60.00\"", "begin=\"20.00\" end=\"60.00\""),
       "e.xml:8: interval begins at 20.00, before the previous one ended at 30.000000"},
      {"second definition",
       replace(tiny_edgedata, "end=\"60.00\" id=\"tt\"", "end=\"60.00\" id=\"other\""),
       "e.xml:8: interval id 'other' differs from the first interval's 'tt': one edgeData "
       "definition per file"},
  };
  expect_parse_errors(
      cases, [&](const std::string& text) { io::parse_sumo_edgedata(text, "e.xml", net); });
  CHECK_THROWS_WITH_AS(io::read_sumo_edgedata("/nonexistent/e.xml", net),
                       "/nonexistent/e.xml: cannot open file", ParseError);
}

namespace {

const std::string tiny_routes = R"(<?xml version="1.0" encoding="UTF-8"?>
<routes>
    <vType id="car" vClass="passenger"/>
    <vType id="coach" vClass="bus"/>
    <route id="loop" edges="E0 E1 E2"/>
    <vehicle id="late" depart="20.00" type="coach" route="loop"/>
    <vehicle id="first" depart="1.5">
        <route edges="E0 E1"/>
    </vehicle>
    <trip id="t1" depart="20.00" from="E1" to="E0" via="E2"/>
    <trip id="t0" depart="3" type="car" from="E0" to="E1"/>
</routes>
)";

}  // namespace

TEST_CASE("the route reader keeps vehicles and trips in order of departure") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const std::vector<io::Demand> d = io::parse_sumo_routes(tiny_routes, "r.xml", net);
  REQUIRE(d.size() == 4);
  CHECK(d[0].id == "first");
  CHECK(d[0].depart == 1.5);
  CHECK(d[0].route == std::vector<EdgeId>{net.edge("E0"), net.edge("E1")});
  CHECK(d[0].vehicle_class == passenger);
  CHECK_FALSE(d[0].is_trip());
  CHECK(d[1].id == "t0");
  CHECK(d[1].is_trip());
  CHECK(d[1].from == net.edge("E0"));
  CHECK(d[1].to == net.edge("E1"));
  CHECK(d[2].id == "late");  // 20 s, before t1 at 20 s in the file
  CHECK(d[2].vehicle_class == vehicle_class_bit("bus"));
  CHECK(d[2].route.size() == 3);
  CHECK(d[2].from == net.edge("E0"));
  CHECK(d[2].to == net.edge("E2"));
  CHECK(d[3].id == "t1");
  CHECK(d[3].via == std::vector<EdgeId>{net.edge("E2")});
}

TEST_CASE("bad-input matrix for the route reader") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const std::vector<BadInput> cases = {
      {"malformed XML", replace(tiny_routes, "</vehicle>", "</vehicl>"),
       "r.xml:9: malformed XML: Start-end tags mismatch"},
      {"not routes", "<net>\n</net>\n",
       "r.xml:1: not a SUMO route file: the root element is <net>, expected <routes>"},
      {"unknown edge", replace(tiny_routes, "<route edges=\"E0 E1\"/>", "<route edges=\"E0 E9\"/>"),
       "r.xml:8: edge 'E9' is not in the network tiny.net.xml"},
      {"triggered", replace(tiny_routes, "depart=\"1.5\"", "depart=\"triggered\""),
       "r.xml:7: <vehicle> attribute depart='triggered' is not a finite number"},
      {"negative depart", replace(tiny_routes, "depart=\"3\"", "depart=\"-3\""),
       "r.xml:11: vehicle 't0' departs at a negative time"},
      {"unknown type", replace(tiny_routes, "type=\"coach\"", "type=\"tram\""),
       "r.xml:6: vehicle 'late' has unknown vType 'tram'"},
      {"unknown route", replace(tiny_routes, "route=\"loop\"", "route=\"ring\""),
       "r.xml:6: vehicle 'late' names unknown route 'ring'"},
      {"empty route", replace(tiny_routes, "<route edges=\"E0 E1\"/>", "<route edges=\" \"/>"),
       "r.xml:8: vehicle 'first' has a route without edges"},
      {"no route", replace(tiny_routes, "<route edges=\"E0 E1\"/>", ""),
       "r.xml:7: vehicle 'first' has no route (give route=\"ID\" or a <route> inside)"},
      {"trip without to", replace(tiny_routes, " to=\"E1\"", ""),
       "r.xml:11: <trip> lacks the attribute 'to'"},
      {"repeated id", replace(tiny_routes, "<trip id=\"t0\"", "<trip id=\"t1\""),
       "r.xml:11: vehicle id 't1' appears twice"},
      {"unknown class", replace(tiny_routes, "vClass=\"bus\"", "vClass=\"hovercraft\""),
       "r.xml:4: unknown vehicle class 'hovercraft' of vType 'coach'"},
      {"flow", replace(tiny_routes, "</routes>", "<flow id=\"f\" begin=\"0\"/>\n</routes>"),
       "r.xml:12: <flow> is not supported; give each vehicle or trip"},
  };
  expect_parse_errors(cases,
                      [&](const std::string& text) { io::parse_sumo_routes(text, "r.xml", net); });
}

TEST_CASE("the files of one demand share vTypes and routes, and no vehicle id repeats") {
  const RoadNetwork net = io::parse_sumo_net(tiny_net, "tiny.net.xml");
  const std::string additional = R"(<additional>
    <vType id="coach" vClass="bus"/>
    <route id="loop" edges="E0 E1 E2"/>
    <edgeData id="out" file="edges.xml"/>
</additional>
)";
  const std::string routes = R"(<routes>
    <vehicle id="b" depart="9" type="coach" route="loop"/>
    <trip id="a" depart="4" type="coach" from="E1" to="E2"/>
</routes>
)";
  const std::string more = R"(<routes>
    <trip id="c" depart="1" from="E0" to="E1"/>
</routes>
)";
  const std::vector<io::Demand> d =
      io::parse_sumo_demand({{additional, "a.xml"}, {routes, "r.xml"}, {more, "m.xml"}}, net);
  REQUIRE(d.size() == 3);
  CHECK(d[0].id == "c");  // sorted by departure over all files
  CHECK(d[1].id == "a");
  CHECK(d[1].vehicle_class == vehicle_class_bit("bus"));
  CHECK(d[2].id == "b");
  // SUMO lets a trip start inside a junction; the reader keeps no internal edges.
  const auto inside = io::parse_sumo_routes(replace(more, "from=\"E0\"", "from=\":J1_0\""), "m.xml",
                                            io::parse_sumo_net(tiny_net, "t.net.xml"));
  CHECK_FALSE(inside.at(0).from.valid());
  CHECK(inside.at(0).to == net.edge("E1"));
  CHECK(d[2].route.size() == 3);
  // The order matters as it does to SUMO: a type is known only to the files after its own.
  CHECK_THROWS_WITH_AS(io::parse_sumo_demand({{routes, "r.xml"}, {additional, "a.xml"}}, net),
                       "r.xml:2: vehicle 'b' has unknown vType 'coach'", ParseError);
  CHECK_THROWS_WITH_AS(io::parse_sumo_demand({{additional, "a.xml"},
                                              {routes, "r.xml"},
                                              {replace(more, "id=\"c\"", "id=\"a\""), "m.xml"}},
                                             net),
                       "m.xml:2: vehicle id 'a' appears twice", ParseError);
  CHECK_THROWS_WITH_AS(io::parse_sumo_demand({{additional, "a.xml"}, {additional, "a2.xml"}}, net),
                       "a2.xml:2: vType id 'coach' appears twice", ParseError);
}

}  // namespace test_sumo_parse
