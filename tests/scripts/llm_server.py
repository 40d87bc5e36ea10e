#!/usr/bin/env python3
"""The LLM policy against a real model: examples/llm/serve runs ../shared/models/stories260K.gguf
(llama.cpp through node-llama-cpp) on 127.0.0.1, and

- the server answers OpenAI's wire format: a chat completion whose content, forced by the JSON
  schema, is {"choice": integer in range, "reason": string}, with token usage;
- dynroute-sumo --policy llm on the generated Manhattan (PENETRATION 0.1: about 15 controlled
  vehicles and 50 decisions, as the model's answers take most of the test's time): every controlled
  vehicle arrives, SUMO took every route, decisions by the model and by each fallback cause add up to all
  decisions, the model decided some, and the latency percentiles are reported;
- a server that dies mid-run (killed once the run is under way): the decisions after it fall back,
  none is lost, the model's earlier ones stay counted, and every controlled vehicle arrives;
- the fallback path: against a port where nothing listens, every decision falls back (unreachable,
  then circuit_open once the breaker opens), none is lost, and every controlled vehicle arrives;
- --export-sft on Grid 4x4 (../shared) writes LLaMA-Factory's alpaca and sharegpt files and their
  dataset_info.json entries, one record per decision, answers in the reply format.

The model writes children's stories: nothing here judges its choices. Skipped (exit 77) without
../shared, failed under CI=true.

    llm_server.py SIM SERVE OUT_DIR SHARED_DIR [--doc PAGE]

With --doc, what it saw is also written, with the commit, between the llm_server markers of PAGE
(docs/llm.md): run it by hand so, not from ctest.
"""
import datetime
import json
import os
import platform
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request


PENETRATION = "0.1"  # of the generated Manhattan's 150 vehicles, in every run with a model
SUMMARY = []  # what the test saw, also written to OUT_DIR/summary.txt (run_tests.sh prints it)


def say(line):
    print(line)
    SUMMARY.append(line)


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(serve, model, port, log_path):
    log = open(log_path, "w")
    server = subprocess.Popen([serve, model, str(port)], stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    deadline = time.monotonic() + 300  # the first start may npm ci the pinned packages
    while time.monotonic() < deadline:
        with open(log_path) as f:
            if "dynroute-llm: ready" in f.read():
                return server
        if server.poll() is not None:
            break
        time.sleep(0.2)
    with open(log_path) as f:
        sys.exit(f"FAILED: the server did not start:\n{f.read()}")


def wire_format(port):
    schema = {"type": "object", "required": ["choice", "reason"], "additionalProperties": False,
              "properties": {"choice": {"type": "integer", "minimum": 1, "maximum": 3},
                             "reason": {"type": "string", "maxLength": 120}}}
    body = {"model": "stories260K", "temperature": 0, "seed": 42, "max_tokens": 96,
            "messages": [{"role": "system", "content": "Reply with JSON."},
                         {"role": "user", "content": "Which path, 1, 2 or 3?"}],
            "response_format": {"type": "json_schema",
                                "json_schema": {"name": "route_choice", "schema": schema}}}
    request = urllib.request.Request(f"http://127.0.0.1:{port}/v1/chat/completions",
                                     data=json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json"})
    started = time.monotonic()
    with urllib.request.urlopen(request, timeout=60) as response:
        reply = json.load(response)
    took = time.monotonic() - started
    content = json.loads(reply["choices"][0]["message"]["content"])
    check(reply["object"] == "chat.completion", f"not a chat completion: {reply}")
    check(isinstance(content["choice"], int) and 1 <= content["choice"] <= 3,
          f"choice out of range: {content}")
    check(isinstance(content["reason"], str), f"reason not a string: {content}")
    check(reply["usage"]["prompt_tokens"] > 0 and reply["usage"]["completion_tokens"] > 0,
          f"no token usage: {reply['usage']}")
    say(f"wire format: choice {content['choice']}, {reply['usage']}, {took * 1000:.0f} ms")


def run(sim, *args):
    result = subprocess.run([sim, *args], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"FAILED: {' '.join(args)}: exit {result.returncode}\n{result.stdout}\n"
                 f"{result.stderr}")
    return result.stdout


def load(out):
    with open(os.path.join(out, "metrics.json")) as f:
        return json.load(f)


def check_arrivals(metrics, where):
    controlled = metrics["groups"]["controlled"]
    check(controlled["count"] > 0 and controlled["arrived"] == controlled["count"],
          f"{where}: {controlled['arrived']} of {controlled['count']} controlled vehicles arrived")
    check(metrics["decisions"]["refused"] == 0, f"{where}: SUMO refused routes")


def llm_run(sim, out, name, url, *options):
    # The generated Manhattan at PENETRATION with --policy llm; every controlled vehicle must
    # arrive. Returns the run's directory and metrics.
    target = os.path.join(out, name)
    run(sim, "--scenario", "manhattan", "--policy", "llm", "--penetration", PENETRATION, "--seed",
        "1", "--llm-url", url, *options, "--out", target)
    metrics = load(target)
    check_arrivals(metrics, name)
    return target, metrics


def with_model(sim, port, out):
    target, metrics = llm_run(sim, out, "llm", f"http://127.0.0.1:{port}/v1", "--llm-model",
                              "stories260K")
    llm = metrics["llm"]
    check(llm["decisions"] == metrics["decisions"]["count"] > 0, f"llm: decisions {llm}")
    check(llm["by_model"] + llm["fallback_total"] == llm["decisions"], f"llm: lost decisions {llm}")
    check(llm["by_model"] > 0, f"llm: the model decided nothing: {llm}")
    check(llm["requests"] > 0 and llm["prompt_tokens"] > 0, f"llm: no requests: {llm}")
    latency = metrics["timing"]["llm_latency_ms"]
    check(latency["p50"] > 0 and latency["p95"] >= latency["p50"], f"llm: latency {latency}")
    with open(os.path.join(target, "decisions.jsonl")) as f:
        lines = [json.loads(line) for line in f]
    by_model = [d for d in lines if d["policy"] == "llm"]
    check(len(by_model) == llm["by_model"], "llm: decisions.jsonl disagrees with metrics.json")
    check(all("model_reason" in d for d in by_model), "llm: a model decision without its reason")
    say(f"llm: {llm['by_model']} decisions by the model, fallbacks {llm['fallbacks']}, "
          f"{llm['requests']} requests, latency p50 {latency['p50']:.0f} ms, "
          f"p95 {latency['p95']:.0f} ms")


def without_server(sim, out):
    _, metrics = llm_run(sim, out, "llm-down", f"http://127.0.0.1:{free_port()}/v1",
                         "--llm-timeout", "1")
    llm = metrics["llm"]
    fallbacks = llm["fallbacks"]
    check(llm["by_model"] == 0 and llm["fallback_total"] == llm["decisions"] > 0,
          f"llm-down: {llm}")
    check(fallbacks["unreachable"] > 0 and fallbacks["circuit_open"] > 0,
          f"llm-down: expected unreachable, then circuit_open: {fallbacks}")
    say(f"llm-down: all {llm['decisions']} decisions fell back: {fallbacks}")


def server_dies(sim, serve, model, out):
    # --llm-timeout 15: before the kill the model must answer. On a busy machine its replies took
    # up to 6 s; with 2 s every request timed out and the breaker opened before any answer. Once
    # the server is dead, connections are refused at once, whatever the timeout.
    port = free_port()
    server = start_server(serve, model, port, os.path.join(out, "dying-server.log"))
    target = os.path.join(out, "llm-dies")
    log_path = os.path.join(out, "llm-dies.stderr")
    with open(log_path, "w") as log:
        driver = subprocess.Popen(
            [sim, "--scenario", "manhattan", "--policy", "llm", "--penetration", PENETRATION,
             "--seed", "1", "--llm-url", f"http://127.0.0.1:{port}/v1", "--llm-timeout", "15",
             "--out", target],
            stdout=subprocess.DEVNULL, stderr=log)
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and driver.poll() is None:
            time.sleep(0.1)
            with open(log_path) as f:
                if " 10 %" in f.read():
                    break
        os.killpg(server.pid, signal.SIGKILL)  # dies, without a word
        server.wait(timeout=30)
        driver.wait(timeout=600)
    with open(log_path) as f:
        stderr = f.read()
    check(driver.returncode == 0, f"llm-dies: exit {driver.returncode}\n{stderr}")
    metrics = load(target)
    check_arrivals(metrics, "llm-dies")
    llm = metrics["llm"]
    check(llm["by_model"] > 0 and llm["fallbacks"]["unreachable"] > 0
          and llm["fallbacks"]["circuit_open"] > 0,
          f"llm-dies: expected model decisions, then unreachable, then the breaker open: {llm}")
    check(llm["by_model"] + llm["fallback_total"] == llm["decisions"] == metrics["decisions"]["count"],
          f"llm-dies: lost decisions: {llm}")
    # In decision order: no decision by the model after the first that found the server gone
    # (beyond the batch then in flight, at most 4 requests, --llm-concurrency).
    with open(os.path.join(target, "decisions.jsonl")) as f:
        lines = [json.loads(line) for line in f]
    gone = [i for i, d in enumerate(lines) if any("unreachable" in x for x in d["fallbacks"])]
    check(gone and all(d["policy"] != "llm" for d in lines[gone[0] + 4:]),
          "llm-dies: the model still decided after the server died")
    say(f"llm-dies: the server killed at 10 %: {llm['by_model']} decisions by the model before, "
        f"{llm['fallback_total']} fell back ({llm['fallbacks']}), all controlled vehicles arrived")


def export_sft(sim, out, shared):
    cfg = os.path.join(shared, "data", "resco", "grid4x4", "grid4x4.sumocfg")
    target = os.path.join(out, "sft-run")
    sft = os.path.join(out, "sft", "grid4x4.json")
    run(sim, "--sumocfg", cfg, "--policy", "rules", "--end", "900", "--export-sft", sft,
        "--out", target)
    decisions = load(target)["decisions"]["count"]
    folder = os.path.dirname(sft)
    with open(os.path.join(folder, "grid4x4.alpaca.json")) as f:
        alpaca = json.load(f)
    with open(os.path.join(folder, "grid4x4.sharegpt.json")) as f:
        sharegpt = json.load(f)
    with open(os.path.join(folder, "dataset_info.json")) as f:
        info = json.load(f)
    check(len(alpaca) == len(sharegpt) == decisions > 0,
          f"sft: {len(alpaca)} alpaca, {len(sharegpt)} sharegpt records for {decisions} decisions")
    check(set(alpaca[0]) == {"instruction", "input", "output", "system"}, f"alpaca: {alpaca[0]}")
    turns = sharegpt[0]["conversations"]
    check([t["from"] for t in turns] == ["human", "gpt"] and set(turns[0]) == {"from", "value"},
          f"sharegpt: {sharegpt[0]}")
    for record in alpaca:
        answer = json.loads(record["output"])
        paths = record["instruction"].count("\n- path")
        check(1 <= answer["choice"] <= paths and isinstance(answer["reason"], str),
              f"sft: an answer out of the reply format: {record['output']}")
    check(info["grid4x4_alpaca"]["file_name"] == "grid4x4.alpaca.json"
          and info["grid4x4_alpaca"]["columns"] == {"prompt": "instruction", "query": "input",
                                                    "response": "output", "system": "system"},
          f"dataset_info alpaca: {info}")
    check(info["grid4x4_sharegpt"]["formatting"] == "sharegpt"
          and info["grid4x4_sharegpt"]["columns"]["messages"] == "conversations"
          and info["grid4x4_sharegpt"]["tags"]["user_tag"] == "human",
          f"dataset_info sharegpt: {info}")
    say(f"sft: {decisions} records from Grid 4x4 (rules), alpaca and sharegpt")


def commit_stamp():
    root = os.path.dirname(os.path.abspath(__file__))
    git = lambda *args: subprocess.run(["git", "-C", root, *args], capture_output=True, text=True,
                                       check=True).stdout.strip()
    dirty = git("status", "--porcelain", "--untracked-files=no")
    return git("rev-parse", "--short", "HEAD") + (" (with uncommitted changes)" if dirty else "")


def write_doc(page):
    start, end = "<!-- llm_server:", "<!-- /llm_server -->"
    with open(page) as f:
        text = f.read()
    if start not in text or end not in text:
        sys.exit(f"FAILED: {page} has no llm_server markers")
    day = datetime.date.today().isoformat()
    section = [start + " written by tests/scripts/llm_server.py --doc; edit the script, not this"
               " section -->", "",
               f"Measured by `tests/scripts/llm_server.py` at commit {commit_stamp()}, {day}, on "
               f"{platform.machine()} with {os.cpu_count()} cores (the generated Manhattan, seed 1, "
               f"penetration {PENETRATION}, stories260K on one thread):", ""]
    section += ["- " + line for line in SUMMARY] + ["", end]
    head, rest = text.split(start, 1)
    tail = rest.split(end, 1)[1]
    with open(page, "w") as f:
        f.write(head + "\n".join(section) + tail)


def main():
    sim, serve, out, shared = sys.argv[1:5]
    doc = sys.argv[6] if len(sys.argv) > 6 and sys.argv[5] == "--doc" else None
    model = os.path.join(shared, "models", "stories260K.gguf")
    shutil.rmtree(out, ignore_errors=True)  # (no summary of an earlier run survives a skip)
    if not os.path.exists(model):
        if os.environ.get("CI") == "true":
            sys.exit(f"FAILED: CI=true but the shared model is missing: {model}")
        print(f"SKIPPED: the LLM tests need the shared model ({model})")
        sys.exit(77)
    os.makedirs(out)
    port = free_port()
    log_path = os.path.join(out, "server.log")
    server = start_server(serve, model, port, log_path)
    try:
        print(f"server: port {port}")
        say(f"server: started on 127.0.0.1 ({model})")
        wire_format(port)
        with_model(sim, port, out)
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=30)
    with open(log_path) as f:
        log = f.read()
    check("stopping after" in log, f"the server did not stop on SIGTERM:\n{log}")
    say("server: " + [l for l in log.splitlines() if "stopping after" in l][0])
    server_dies(sim, serve, model, out)
    without_server(sim, out)
    export_sft(sim, out, shared)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write("\n".join(SUMMARY) + "\n")
    if doc:
        write_doc(doc)


if __name__ == "__main__":
    main()
