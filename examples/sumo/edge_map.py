#!/usr/bin/env python3
"""Where two dynroute-sumo runs differ, edge by edge: the vehicle-seconds spent on each edge in run
B minus run A, drawn on the net (red: B spent more time there, blue: less), with the places where
B's navigator decided marked. Prints the totals and the edges that differ most. The seconds come
from SUMO's vehroutes.xml: each vehicle's last route with the time it left each edge, an edge's
time running from the previous exit (or the departure: the wait to be inserted is not in it) to
its own; the junctions between edges count with one of their neighbours, and a teleport's time
with the edges it skipped.

    edge_map.py --out map.png [--net NET] [--top N] RUN_A RUN_B

The net is the one RUN_A's metrics.json names (provenance.net) unless --net is given; both runs
must have read the same net. Exit status 2, with the file named, for a missing or unreadable
input."""
import argparse
import gzip
import json
import os
import sys
import xml.etree.ElementTree as ET


class InputError(Exception):
    pass


def open_xml(path):
    try:
        return gzip.open(path, "rb") if path.endswith(".gz") else open(path, "rb")
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}") from e


def parse_xml(path, tags):
    """The elements of these tags, read as the file streams by."""
    with open_xml(path) as f:
        try:
            for _, element in ET.iterparse(f):
                if element.tag in tags:
                    yield element
        except ET.ParseError as e:
            raise InputError(f"{path}: not XML ({e})") from e


def read_metrics(run):
    path = os.path.join(run, "metrics.json")
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}") from e
    except ValueError as e:
        raise InputError(f"{path}: not JSON ({e})") from e


def vehroutes_path(run, metrics):
    """The run's own DIR/vehroutes.xml, else the file its metrics.json names (a user's
    --vehroute-output)."""
    path = os.path.join(run, "vehroutes.xml")
    if not os.path.exists(path):
        path = metrics.get("provenance", {}).get("vehroutes") or path
    if not os.path.exists(path):
        raise InputError(f"{path} is missing: the run's SUMO wrote no vehicle routes "
                         "(dynroute-sumo writes them since the edge map came; rerun the run)")
    return path


def vehicle_seconds(path, end=None):
    """{edge id: seconds summed over the vehicles}, from each vehicle's route and exit times. SUMO
    pads the exit times of the edges a vehicle had not left when the run ended with -1: the first
    of those is the edge it was on, credited up to `end` (the run's end; left out without it)."""
    seconds, vehicles, timed = {}, 0, 0
    for vehicle in parse_xml(path, {"vehicle"}):
        routes = [r for r in vehicle.iter("route") if r.get("exitTimes")]
        vehicles += 1
        timed += bool(routes)
        if routes:
            add_route_seconds(path, vehicle, routes[-1], end, seconds)
        vehicle.clear()
    if vehicles and not timed:
        raise InputError(f"{path}: none of its {vehicles} vehicles has exit times (SUMO writes "
                         "them with --vehroute-output.exit-times true)")
    return seconds


def add_route_seconds(path, vehicle, route, end, seconds):
    try:
        before = float(vehicle.get("depart"))
        exits = [float(t) for t in route.get("exitTimes").split()]
    except (TypeError, ValueError) as e:
        raise InputError(f"{path}: vehicle {vehicle.get('id')}'s depart or exit times cannot be "
                         f"read ({e})") from e
    for edge, leave in zip(route.get("edges", "").split(), exits):
        if leave < 0:  # still on this edge at the end
            if end is not None:
                seconds[edge] = seconds.get(edge, 0.0) + max(0.0, end - before)
            return
        seconds[edge] = seconds.get(edge, 0.0) + leave - before
        before = leave


def edge_shapes(net_path):
    """{edge id: [(x, y), ...]}, each normal edge's first lane's shape."""
    shapes = {}
    for edge in parse_xml(net_path, {"edge"}):
        if edge.get("function") == "internal":
            continue
        lane = edge.find("lane")
        if lane is not None and lane.get("shape"):
            points = [tuple(map(float, p.split(",")[:2])) for p in lane.get("shape").split()]
            shapes[edge.get("id")] = points
        edge.clear()
    if not shapes:
        raise InputError(f"{net_path}: no edges with shapes (is it a SUMO .net.xml?)")
    return shapes


def decision_edges(run):
    """{edge id: decisions made there} from the run's decisions.jsonl (empty if it has none)."""
    counts = {}
    path = os.path.join(run, "decisions.jsonl")
    if not os.path.exists(path):
        return counts
    with open(path) as f:
        for number, line in enumerate(f, 1):
            try:
                edge = json.loads(line)["edge"]
            except (ValueError, KeyError) as e:
                raise InputError(f"{path}:{number}: not a decision record ({e})") from e
            counts[edge] = counts.get(edge, 0) + 1
    return counts


def differences(a, b):
    """[(edge, a, b, b - a)] for every edge either run counted, largest |b - a| first."""
    rows = [(e, a.get(e, 0.0), b.get(e, 0.0), b.get(e, 0.0) - a.get(e, 0.0))
            for e in set(a) | set(b)]
    return sorted(rows, key=lambda r: (-abs(r[3]), r[0]))


def report_lines(rows, names, top):
    total_a = sum(r[1] for r in rows)
    total_b = sum(r[2] for r in rows)
    lines = [f"vehicle-seconds on the net's edges: {names[0]} {total_a:.0f}, {names[1]} "
             f"{total_b:.0f}, {names[1]} - {names[0]} {total_b - total_a:+.0f}",
             f"| edge | {names[0]} s | {names[1]} s | difference s |", "|---|---|---|---|"]
    lines += [f"| {edge} | {a:.0f} | {b:.0f} | {d:+.0f} |" for edge, a, b, d in rows[:top]]
    return lines


def colour_limit(differences):
    """Where the colour scale ends: the 95th percentile of the edges' |differences| (at least 1),
    so that one edge with a huge difference does not wash out all the others; the edges beyond
    get the scale's last colour, and the table lists them."""
    sizes = sorted(abs(d) for d in differences if d != 0)
    if not sizes:
        return 1.0
    return max(1.0, sizes[min(len(sizes) - 1, int(0.95 * len(sizes)))])


def draw(shapes, rows, decided, names, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.colors import TwoSlopeNorm

    diff = {r[0]: r[3] for r in rows}
    largest = colour_limit(list(diff.values()))
    fig, ax = plt.subplots(figsize=(9, 8))
    ax.add_collection(LineCollection(list(shapes.values()), colors="0.85", linewidths=0.6))
    changed = [e for e in shapes if diff.get(e, 0.0) != 0.0]
    lines = LineCollection([shapes[e] for e in changed], cmap="RdBu_r",
                           norm=TwoSlopeNorm(0.0, -largest, largest),
                           linewidths=[0.8 + 3.2 * min(abs(diff[e]) / largest, 1.0)
                                       for e in changed])
    lines.set_array([diff[e] for e in changed])
    ax.add_collection(lines)
    points = [(shapes[e][-1], n) for e, n in decided.items() if e in shapes]
    if points:
        ax.scatter([p[0] for p, _ in points], [p[1] for p, _ in points],
                   s=[6 + 2 * n ** 0.5 for _, n in points], c="k", marker="o", zorder=3,
                   label=f"{names[1]}'s decisions (at the end of the vehicle's edge)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), fontsize=8, frameon=False)
    clipped = max([abs(d) for d in diff.values()] + [0.0]) > largest
    fig.colorbar(lines, ax=ax, shrink=0.7, extend="both" if clipped else "neither",
                 label=f"vehicle-seconds, {names[1]} - {names[0]} (red: more in {names[1]})"
                 + (f"; the scale ends at \u00b1{largest:.0f}" if clipped else ""))
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(f"Where {names[1]} spent more (red) or less (blue) time than {names[0]}")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def run_name(run, metrics):
    name = metrics.get("policy", os.path.basename(os.path.normpath(run)))
    return name + ("+coord" if metrics.get("coordination") == "on" else "")


def edge_map(run_a, run_b, out, net=None, top=10):
    """Draws the map of run_b against run_a into out; returns the totals line and the table of the
    `top` edges that differ most. Raises InputError for a missing or unreadable input."""
    metrics = [read_metrics(run_a), read_metrics(run_b)]
    nets = [m.get("provenance", {}).get("net") for m in metrics]
    chosen = net or nets[0]
    if not chosen:
        raise InputError(f"{run_a}/metrics.json names no net: give --net")
    shapes = edge_shapes(chosen)
    other = nets[1] if not net and nets[1] else chosen
    if os.path.abspath(other) != os.path.abspath(chosen) and edge_shapes(other) != shapes:
        # (each run of a generated scenario has its own copy of the net)
        raise InputError(f"the runs read different nets: {chosen} and {other}")
    runs = (run_a, run_b)
    seconds = [vehicle_seconds(vehroutes_path(r, m), m.get("end")) for r, m in zip(runs, metrics)]
    names = [run_name(r, m) for r, m in zip(runs, metrics)]
    if names[0] == names[1]:
        names = ["A", "B"]
    rows = differences(*seconds)
    draw(shapes, rows, decision_edges(run_b), names, out)
    return report_lines(rows, names, top)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--net", help="the SUMO net (default: the one RUN_A's metrics.json names)")
    parser.add_argument("--top", type=int, default=10, help="edges listed (default 10)")
    parser.add_argument("run_a")
    parser.add_argument("run_b")
    args = parser.parse_args()
    try:
        lines = edge_map(args.run_a, args.run_b, args.out, args.net, args.top)
    except InputError as e:
        print(f"edge_map.py: {e}", file=sys.stderr)
        sys.exit(2)
    print("\n".join(lines))
    print(f"map: {args.out}")


if __name__ == "__main__":
    main()
