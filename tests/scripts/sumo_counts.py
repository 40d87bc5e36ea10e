#!/usr/bin/env python3
"""Counts in a SUMO .net.xml(.gz), computed independently of dynroute's C++ reader.

Prints one "key value" line per count. The C++ tests compare these with what dynroute reads.
Only the standard library is used (xml.etree), so the counts come by a different route.
With --turn-lanes it prints instead, per car turn, "FROM TO MASK": the lanes of FROM (bit i:
lane index i) with a car connection into TO.
"""
import gzip
import sys
import xml.etree.ElementTree as ET


def admits_passenger(lane):
    allow = lane.get("allow")
    if allow is not None:
        names = allow.split()
        return "passenger" in names or "all" in names
    disallow = lane.get("disallow")
    if disallow is not None:
        names = disallow.split()
        return "passenger" not in names and "all" not in names
    return True


def main(path, turn_lanes=False):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        root = ET.parse(f).getroot()
    normal = {}  # edge id -> list of lanes
    for edge in root.iter("edge"):
        if edge.get("function") in ("internal", "crossing", "walkingarea"):
            continue
        normal[edge.get("id")] = edge.findall("lane")
    car_edges = {e for e, lanes in normal.items() if any(admits_passenger(l) for l in lanes)}
    junctions = [j for j in root.iter("junction") if j.get("type") != "internal"]
    programs = {}
    for tl in root.iter("tlLogic"):
        programs.setdefault(tl.get("id"), tl)
    connections = 0
    car_turns = set()
    lanes_of_turn = {}
    signalised = 0
    for c in root.iter("connection"):
        a, b = c.get("from"), c.get("to")
        if a not in normal or b not in normal:
            continue
        connections += 1
        if c.get("tl") in programs:
            signalised += 1
        la = normal[a][int(c.get("fromLane"))]
        lb = normal[b][int(c.get("toLane"))]
        if a in car_edges and b in car_edges and admits_passenger(la) and admits_passenger(lb):
            car_turns.add((a, b))
            lanes_of_turn[(a, b)] = lanes_of_turn.get((a, b), 0) | 1 << int(c.get("fromLane"))
    if turn_lanes:
        for (a, b), mask in sorted(lanes_of_turn.items()):
            print(a, b, mask)
        return
    cycle_sum = sum(sum(float(p.get("duration")) for p in tl.iter("phase")) for tl in programs.values())
    print("junctions", len(junctions))
    print("edges", len(normal))
    print("lanes", sum(len(l) for l in normal.values()))
    print("car_edges", len(car_edges))
    print("connections", connections)
    print("signalised_connections", signalised)
    print("car_turns", len(car_turns))
    print("traffic_lights", len(programs))
    print("cycle_sum_ms", round(cycle_sum * 1000))


if __name__ == "__main__":
    if sys.argv[1] == "--turn-lanes":
        main(sys.argv[2], turn_lanes=True)
    else:
        main(sys.argv[1])
