#!/usr/bin/env python3
"""Writes the committed seed corpora of the fuzz harnesses (tests/fuzz/corpus/NAME/seed_*), small
inputs of our own, and, with --shared DIR OUT, cut-down copies of shared nets and demand into
OUT/NAME (generated into the build directory, never committed). Regression inputs found by the
fuzzers live beside the seeds as corpus/NAME/crash_* and are kept as they are."""
import argparse
import gzip
import lzma
import pathlib
import random
import re

HERE = pathlib.Path(__file__).resolve().parent
TINY_NET = (HERE.parent / "scripts" / "tiny.net.xml").read_text()

# J0 -E0-> J1 (signalised, an internal lane) -E1-> J2 -E2-> J0.
LOOP_NET = """<net version="1.9">
  <edge id=":J1_0" function="internal"><lane id=":J1_0_0" index="0" speed="5" length="6"/></edge>
  <edge id="E0" from="J0" to="J1"><lane id="E0_0" index="0" speed="13.9" length="100"/></edge>
  <edge id="E1" from="J1" to="J2"><lane id="E1_0" index="0" speed="8" length="50"/>
    <lane id="E1_1" index="1" speed="8" length="50" allow="bus"/></edge>
  <edge id="E2" from="J2" to="J0"><lane id="E2_0" index="0" speed="10" length="80"/></edge>
  <tlLogic id="J1" type="static" programID="0" offset="7">
    <phase duration="30" state="Gr"/><phase duration="3" state="yr"/><phase duration="20" state="rG"/>
  </tlLogic>
  <junction id="J0" type="priority" x="0" y="0"/>
  <junction id="J1" type="traffic_light" x="100" y="0"/>
  <junction id="J2" type="priority" x="150" y="0"/>
  <connection from="E0" to="E1" fromLane="0" toLane="0" via=":J1_0_0" tl="J1" linkIndex="0" dir="s" state="O"/>
  <connection from="E1" to="E2" fromLane="0" toLane="0" dir="r" state="M"/>
  <connection from="E2" to="E0" fromLane="0" toLane="0" dir="r" state="M"/>
  <connection from=":J1_0" to="E1" fromLane="0" toLane="0" dir="s" state="M"/>
</net>
"""

SEEDS = {
    "sumo_net": {"loop.net.xml": LOOP_NET, "tiny.net.xml": TINY_NET,
                 "loop.net.xml.gz": gzip.compress(LOOP_NET.encode(), mtime=0),
                 "generated": b"\x00" + bytes(range(1, 120)),
                 "generated_valid": b"\x00\x27" + bytes(range(2, 140))},
    "text_graph": {
        "dimacs.gr": b"\x00c a 3-node DIMACS graph\np sp 3 3\na 1 2 5\na 2 3 7\na 3 1 0\n",
        "pace.gr": b"\x01c PACE\np tw 4 3\n1 2\n2 3\n3 4\n",
        "big_header.gr": b"\x01p tw 6 365051148\n",
    },
    "sumo_routes": {
        "routes.rou.xml": (HERE.parent / "scripts" / "tiny.rou.xml").read_text(),
        "two_files.xml": '<additional><vType id="bus" vClass="bus"/><route id="r" edges="E0 E1"/>'
                         '</additional>\0<routes><vehicle id="v" type="bus" route="r" depart="3"/>'
                         '<trip id="t" depart="1.5" from="E0" to="E1" via="E1"/></routes>',
    },
    "sumo_edgedata": {"tiny.edgedata.xml": (HERE.parent / "scripts" / "tiny.edgedata.xml").read_text()},
    "llm_reply": {
        "plain": b"\x00{\"choice\": 2, \"reason\": \"fewer lights\"}",
        "fenced": b"\x05```json\n{\"reason\": \"caf\\u00e9\", \"choice\": \"1\"}\n```",
        "forbidden": b"\x01{\"choice\": 1, \"reason\": \"r\"}",
        "story": b"\x12Once upon a time",
    },
    "cli": {
        "ksp_grid": b"\x00--grid\n6x6\n--from\n0\n--to\n35\n-k\n4\n--json",
        "ksp_esx": b"\x00--grid\n5x7\n--repeat\n5\n--random-pairs\n3\n-k\n3\n--algorithm\nesx",
        "ksp_yen": b"\x00--grid\n4x4\n--from\n3\n--to\n12\n-k\n5\n--algorithm\nyen\n--time-cap-ms\n50",
        "sumo_request": b"\x01--scenario\nmanhattan\n--policy\nbayes\n--request\nE0:E1:0.15",
        "sumo_options": b"\x01--sumocfg\nx.sumocfg\n--penetration\n0.3\n--alternatives\n4\n--threads\n2",
    },
}


def random_seeds(count, length, seed):
    rng = random.Random(seed)
    return {f"random_{i}": bytes(rng.randrange(256) for _ in range(length)) for i in range(count)}


SEEDS["ksp"] = random_seeds(8, 60, 1)
SEEDS["alternatives"] = random_seeds(8, 61, 2)


def write_committed():
    for name, files in SEEDS.items():
        folder = HERE / "corpus" / name
        folder.mkdir(parents=True, exist_ok=True)
        for file, content in files.items():
            data = content.encode() if isinstance(content, str) else content
            (folder / f"seed_{file}").write_bytes(data)


def cut_net(text, keep_edges):
    """The first keep_edges normal edges of a net, with their junctions, internal edges, signal
    programs and the connections among them: consistent enough to parse, small enough to mutate."""
    normal = re.findall(r'<edge id="([^":][^"]*)" from="([^"]*)" to="([^"]*)"', text)[:keep_edges]
    keep = {e for e, _, _ in normal}
    junctions = {j for _, a, b in normal for j in (a, b)}

    def kept(edge_id):
        return edge_id in keep or (edge_id.startswith(":") and edge_id[1:].rsplit("_", 1)[0] in junctions)

    out = [re.search(r"<net[^>]*>", text).group(0)]
    for block in re.findall(r'<edge id="[^"]*"[^>]*>.*?</edge>', text, re.S):
        if kept(re.match(r'<edge id="([^"]*)"', block).group(1)):
            out.append(block)
    for block in re.findall(r"<junction [^>]*?/>|<junction [^>]*?[^/]>.*?</junction>", text, re.S):
        if re.match(r'<junction id="([^"]*)"', block).group(1) in junctions:
            out.append(block)
    signals = set()
    for conn in re.findall(r"<connection [^>]*/>", text):
        ends = re.search(r'from="([^"]*)" to="([^"]*)"', conn)
        if ends and all(kept(e) for e in ends.groups()):
            out.append(conn)
            signals.update(re.findall(r' tl="([^"]*)"', conn))
    for block in re.findall(r"<tlLogic.*?</tlLogic>", text, re.S):
        if re.match(r'<tlLogic id="([^"]*)"', block).group(1) in signals:
            out.append(block)
    out.append("</net>\n")
    return "\n".join(out)


def cut_graph(lines, keep):
    """The first `keep` edge lines of a PACE graph, nodes renumbered 1..n, with a matching header."""
    pairs = [tuple(line.split()) for line in lines if line[0].isdigit()][:keep]
    ids = {}
    for pair in pairs:
        for v in pair:
            ids.setdefault(v, len(ids) + 1)
    body = "".join(f"{ids[u]} {ids[v]}\n" for u, v in pairs)
    return f"p tw {len(ids)} {len(pairs)}\n{body}"


def write_shared(shared, out):
    nets = sorted(pathlib.Path(shared).glob("data/resco/*/*.net.xml"))[:3]
    folder = out / "sumo_net"
    folder.mkdir(parents=True, exist_ok=True)
    for net in nets:
        cut = cut_net(net.read_text(), 6)
        (folder / f"cut_{net.parent.name}.net.xml").write_text(cut)
        (folder / f"cut_{net.parent.name}.net.xml.gz").write_bytes(gzip.compress(cut.encode(), mtime=0))
    graphs = sorted(pathlib.Path(shared).glob("data/roadgraphs/dimacs9_pace16/*.gr.xz"))[:2]
    folder = out / "text_graph"
    folder.mkdir(parents=True, exist_ok=True)
    for graph in graphs:
        with lzma.open(graph, "rt") as f:
            lines = [next(f) for _ in range(200)]
        (folder / f"cut_{graph.name[:-3]}").write_bytes(b"\x01" + cut_graph(lines, 60).encode())
    print(f"cut-down shared inputs in {out}: {len(nets)} nets, {len(graphs)} graphs")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--shared", help="the shared data folder (../shared)")
    parser.add_argument("--out", help="where the cut-down shared inputs go (with --shared)")
    args = parser.parse_args()
    if args.shared:
        write_shared(args.shared, pathlib.Path(args.out))
    else:
        write_committed()
