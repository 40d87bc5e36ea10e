// Small SUMO nets written out, shared by the tests that need a net they can reason about by hand.
#pragma once

#include <string>

namespace dynroute::testing {

// "in" (300 m, 2 lanes) reaches J1; from there north n1, n2 (400 m) or south s1, s2 (410 m) to J4,
// then "out". A spur from J1 ("spur", then "end") is the only way to J7. All at 13.9 m/s, single
// lanes but "in", priority junctions.
inline const std::string diamond_net = R"(<net version="1.9">
    <edge id="in" from="J0" to="J1"><lane id="in_0" index="0" speed="13.9" length="300"/>
                                     <lane id="in_1" index="1" speed="13.9" length="300"/></edge>
    <edge id="n1" from="J1" to="J2"><lane id="n1_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="n2" from="J2" to="J4"><lane id="n2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="s1" from="J1" to="J3"><lane id="s1_0" index="0" speed="13.9" length="210"/></edge>
    <edge id="s2" from="J3" to="J4"><lane id="s2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="out" from="J4" to="J5"><lane id="out_0" index="0" speed="13.9" length="100"/></edge>
    <edge id="spur" from="J1" to="J6"><lane id="spur_0" index="0" speed="13.9" length="50"/></edge>
    <edge id="end" from="J6" to="J7"><lane id="end_0" index="0" speed="13.9" length="50"/></edge>
    <junction id="J0" type="dead_end" x="0" y="0"/>
    <junction id="J1" type="priority" x="300" y="0"/>
    <junction id="J2" type="priority" x="450" y="100"/>
    <junction id="J3" type="priority" x="450" y="-100"/>
    <junction id="J4" type="priority" x="600" y="0"/>
    <junction id="J5" type="dead_end" x="700" y="0"/>
    <junction id="J6" type="priority" x="300" y="50"/>
    <junction id="J7" type="dead_end" x="300" y="100"/>
    <connection from="in" to="n1" fromLane="1" toLane="0" dir="l" state="M"/>
    <connection from="in" to="s1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from="in" to="spur" fromLane="1" toLane="0" dir="l" state="M"/>
    <connection from="n1" to="n2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="s1" to="s2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="n2" to="out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from="s2" to="out" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from="spur" to="end" fromLane="0" toLane="0" dir="s" state="M"/>
</net>)";

// A banned turn: from "in" (at J1) only north n1, n2 (400 m) or the side street "side" (J1 to J6,
// 60 m), a U-turn at J6 onto "back" (J6 to J1; unsignalised, it yields: state m) and then south
// s1, s2 (410 m), to J4 and "out". The south way passes J1 twice; it is the only way to s1, s2.
inline const std::string u_turn_net = R"(<net version="1.9">
    <edge id="in" from="J0" to="J1"><lane id="in_0" index="0" speed="13.9" length="300"/></edge>
    <edge id="n1" from="J1" to="J2"><lane id="n1_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="n2" from="J2" to="J4"><lane id="n2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="side" from="J1" to="J6"><lane id="side_0" index="0" speed="13.9" length="60"/></edge>
    <edge id="back" from="J6" to="J1"><lane id="back_0" index="0" speed="13.9" length="60"/></edge>
    <edge id="s1" from="J1" to="J3"><lane id="s1_0" index="0" speed="13.9" length="210"/></edge>
    <edge id="s2" from="J3" to="J4"><lane id="s2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="out" from="J4" to="J5"><lane id="out_0" index="0" speed="13.9" length="100"/></edge>
    <junction id="J0" type="dead_end" x="0" y="0"/>
    <junction id="J1" type="priority" x="300" y="0"/>
    <junction id="J2" type="priority" x="450" y="100"/>
    <junction id="J3" type="priority" x="450" y="-100"/>
    <junction id="J4" type="priority" x="600" y="0"/>
    <junction id="J5" type="dead_end" x="700" y="0"/>
    <junction id="J6" type="priority" x="300" y="-60"/>
    <connection from="in" to="n1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from="in" to="side" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from="side" to="back" fromLane="0" toLane="0" dir="t" state="m"/>
    <connection from="back" to="s1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from="n1" to="n2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="s1" to="s2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="n2" to="out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from="s2" to="out" fromLane="0" toLane="0" dir="l" state="M"/>
</net>)";

// A fork: E0 has a sidewalk (lane 0), a straight-on lane (1, into E1) and a left-turn lane (2,
// into E2); E1 and E2 have one lane each and end at dead ends.
inline const std::string fork_net = R"(<?xml version="1.0" encoding="UTF-8"?>
<net version="1.9">
    <edge id="E0" from="J0" to="J1" priority="1">
        <lane id="E0_0" index="0" allow="pedestrian" speed="2.00" length="100.00" shape="0,0 100,0"/>
        <lane id="E0_1" index="1" speed="10.00" length="100.00" shape="0,3 100,3"/>
        <lane id="E0_2" index="2" speed="10.00" length="100.00" shape="0,6 100,6"/>
    </edge>
    <edge id="E1" from="J1" to="J2" priority="1">
        <lane id="E1_0" index="0" speed="10.00" length="50.00" shape="100,0 150,0"/>
    </edge>
    <edge id="E2" from="J1" to="J3" priority="1">
        <lane id="E2_0" index="0" speed="10.00" length="50.00" shape="100,0 100,50"/>
    </edge>
    <junction id="J0" type="dead_end" x="0.00" y="0.00"/>
    <junction id="J1" type="priority" x="100.00" y="0.00"/>
    <junction id="J2" type="dead_end" x="150.00" y="0.00"/>
    <junction id="J3" type="dead_end" x="100.00" y="50.00"/>
    <connection from="E0" to="E1" fromLane="1" toLane="0" dir="s" state="M"/>
    <connection from="E0" to="E2" fromLane="2" toLane="0" dir="l" state="m"/>
</net>
)";

// The fork again, signalised at J1 (a 60 s cycle: link 0, lane 1 into E1, and link 1, lane 2 into
// E1, green 30 s; link 2, lane 2 into E2, green 15 s), lane 0 a bus lane into E1 and lane 2
// shared by both turns; E4 feeds E0 with its one lane (a single turn: nothing turn-specific).
inline const std::string signal_net = R"(<?xml version="1.0" encoding="UTF-8"?>
<net version="1.9">
    <edge id="E4" from="J4" to="J0" priority="1">
        <lane id="E4_0" index="0" speed="10.00" length="80.00" shape="-80,0 0,0"/>
    </edge>
    <edge id="E0" from="J0" to="J1" priority="1">
        <lane id="E0_0" index="0" allow="bus" speed="10.00" length="100.00" shape="0,0 100,0"/>
        <lane id="E0_1" index="1" speed="10.00" length="100.00" shape="0,3 100,3"/>
        <lane id="E0_2" index="2" speed="10.00" length="100.00" shape="0,6 100,6"/>
    </edge>
    <edge id="E1" from="J1" to="J2" priority="1">
        <lane id="E1_0" index="0" speed="10.00" length="50.00" shape="100,0 150,0"/>
    </edge>
    <edge id="E2" from="J1" to="J3" priority="1">
        <lane id="E2_0" index="0" speed="10.00" length="50.00" shape="100,0 100,50"/>
    </edge>
    <tlLogic id="J1" type="static" programID="0" offset="0">
        <phase duration="15" state="GGG"/>
        <phase duration="15" state="GGr"/>
        <phase duration="30" state="rrr"/>
    </tlLogic>
    <junction id="J4" type="dead_end" x="-80.00" y="0.00"/>
    <junction id="J0" type="priority" x="0.00" y="0.00"/>
    <junction id="J1" type="traffic_light" x="100.00" y="0.00"/>
    <junction id="J2" type="dead_end" x="150.00" y="0.00"/>
    <junction id="J3" type="dead_end" x="100.00" y="50.00"/>
    <connection from="E4" to="E0" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from="E0" to="E1" fromLane="0" toLane="0" tl="J1" linkIndex="0" dir="s" state="O"/>
    <connection from="E0" to="E1" fromLane="1" toLane="0" tl="J1" linkIndex="0" dir="s" state="O"/>
    <connection from="E0" to="E1" fromLane="2" toLane="0" tl="J1" linkIndex="1" dir="s" state="O"/>
    <connection from="E0" to="E2" fromLane="2" toLane="0" tl="J1" linkIndex="2" dir="l" state="o"/>
</net>
)";

// Three ways from "in" to "out", each with a signal halfway: north n1, n2 (400 m) and middle
// m1, m2 (405 m) red for the first 60 s of their 100 s cycles, south s1, s2 (410 m) green only
// from 20 to 40 s. By the plans' average waits (18 s north and middle, 32 s south) south is the
// slowest; a vehicle reaching the signals at about 30 s finds only south's green.
inline const std::string signal_choice_net = R"(<net version="1.9">
    <edge id="in" from="J0" to="J1"><lane id="in_0" index="0" speed="13.9" length="300"/></edge>
    <edge id="n1" from="J1" to="J2"><lane id="n1_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="n2" from="J2" to="J4"><lane id="n2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="m1" from="J1" to="J8"><lane id="m1_0" index="0" speed="13.9" length="205"/></edge>
    <edge id="m2" from="J8" to="J4"><lane id="m2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="s1" from="J1" to="J3"><lane id="s1_0" index="0" speed="13.9" length="210"/></edge>
    <edge id="s2" from="J3" to="J4"><lane id="s2_0" index="0" speed="13.9" length="200"/></edge>
    <edge id="out" from="J4" to="J5"><lane id="out_0" index="0" speed="13.9" length="100"/></edge>
    <tlLogic id="J2" type="static" programID="0" offset="0">
        <phase duration="60" state="r"/>
        <phase duration="40" state="G"/>
    </tlLogic>
    <tlLogic id="J8" type="static" programID="0" offset="0">
        <phase duration="60" state="r"/>
        <phase duration="40" state="G"/>
    </tlLogic>
    <tlLogic id="J3" type="static" programID="0" offset="0">
        <phase duration="20" state="r"/>
        <phase duration="20" state="G"/>
        <phase duration="60" state="r"/>
    </tlLogic>
    <junction id="J0" type="dead_end" x="0" y="0"/>
    <junction id="J1" type="priority" x="300" y="0"/>
    <junction id="J2" type="traffic_light" x="450" y="100"/>
    <junction id="J8" type="traffic_light" x="450" y="0"/>
    <junction id="J3" type="traffic_light" x="450" y="-100"/>
    <junction id="J4" type="priority" x="600" y="0"/>
    <junction id="J5" type="dead_end" x="700" y="0"/>
    <connection from="in" to="n1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from="in" to="m1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="in" to="s1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from="n1" to="n2" fromLane="0" toLane="0" tl="J2" linkIndex="0" dir="s" state="O"/>
    <connection from="m1" to="m2" fromLane="0" toLane="0" tl="J8" linkIndex="0" dir="s" state="O"/>
    <connection from="s1" to="s2" fromLane="0" toLane="0" tl="J3" linkIndex="0" dir="s" state="O"/>
    <connection from="n2" to="out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from="m2" to="out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="s2" to="out" fromLane="0" toLane="0" dir="l" state="M"/>
</net>)";

}  // namespace dynroute::testing
