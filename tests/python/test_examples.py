"""The scripts in examples/python run and print what they promise."""

import os
import pathlib
import subprocess
import sys

import dynroute

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


def run(script, *args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_k_shortest_paths_example(grid_net_file):
    out = run("k_shortest_paths.py", grid_net_file, "A0A1", "D3D2", "-k", "4")
    net = dynroute.read_sumo_net(str(grid_net_file))
    best = dynroute.KShortestPaths(net).paths("A0A1", "D3D2", 4)
    lines = out.splitlines()
    start = lines.index("the 4 shortest routes from A0A1 to D3D2:") + 1
    routes = [line.split("edges")[1].split() for line in lines[start:start + 4]]
    assert routes == [p.edges for p in best]
    assert "3 alternatives sharing at most half their length" in out
    assert "pairwise similarity" in out


def test_custom_policy_example(scenario, tmp_path):
    out = run("custom_policy.py", scenario, "--out", tmp_path, "--end", "300")
    metrics = __import__("json").loads((tmp_path / "metrics.json").read_text())
    stats = metrics["python_policy"]
    assert stats["name"] == "python:fewest_lights"
    assert stats["by_policy"] == stats["decisions"] > 0 and stats["fallback_total"] == 0
    assert f"python:fewest_lights: {stats['by_policy']} of {stats['decisions']} decisions" in out
    lines = (tmp_path / "decisions.jsonl").read_text().splitlines()
    assert all('"model_reason":"' in line and "traffic lights, within 10 %" in line
               for line in lines)
