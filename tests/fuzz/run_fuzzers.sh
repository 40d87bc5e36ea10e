#!/usr/bin/env bash
# Builds the libFuzzer harnesses with Clang (build/fuzz) and runs each for a bounded time, printing
# its execution count; any crash fails the script and leaves the input in build/fuzz/crashes/NAME.
#   bash tests/fuzz/run_fuzzers.sh [SECONDS_EACH] [NAME...]     # default 45 s, every harness
# Two fuzzers run at once (FUZZ_JOBS=N to change). The corpora grow in build/fuzz/corpus/NAME,
# seeded from tests/fuzz/corpus/NAME and, when ../shared is there, cut-down shared nets and graphs.
# Needs: apt-get install clang libclang-rt-14-dev libfuzzer-14-dev (docs/fuzzing.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-45}"
shift || true
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  names=(sumo_net text_graph sumo_routes sumo_edgedata llm_reply cli ksp alternatives)
fi
jobs="${FUZZ_JOBS:-2}"
build="$root/build/fuzz"
shared="${DYNROUTE_SHARED_DIR:-$root/../shared}"

source "$root/cmake/debian_deps.sh"
dynroute_install_fuzz_deps
CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDYNROUTE_BUILD_FUZZERS=ON -DDYNROUTE_BUILD_EXAMPLES=OFF -DDYNROUTE_BUILD_BENCHMARKS=OFF \
  -DDYNROUTE_BUILD_PYTHON=OFF \
  -DDYNROUTE_INSTALL=OFF >/dev/null
cmake --build "$build" --target dynroute_fuzzers -j "$(nproc)"

mkdir -p "$build/seeds"
if [ -d "$shared/data" ]; then
  python3 "$root/tests/fuzz/write_seeds.py" --shared "$shared" --out "$build/seeds"
fi

run_one() {
  local name="$1" corpus="$build/corpus/$1" crashes="$build/crashes/$1"
  mkdir -p "$corpus" "$crashes"
  local seeds=("$root/tests/fuzz/corpus/$name")
  [ -d "$build/seeds/$name" ] && seeds+=("$build/seeds/$name")
  local dict=""
  case "$name" in
    sumo_net | sumo_routes | sumo_edgedata) dict="-dict=$root/tests/fuzz/dict/sumo_xml.dict" ;;
    text_graph | llm_reply | cli) dict="-dict=$root/tests/fuzz/dict/$name.dict" ;;
  esac
  local log="$build/logs/$name.log"
  mkdir -p "$build/logs"
  # -rss_limit_mb / -malloc_limit_mb: an input that makes a reader allocate more is a crash.
  if "$build/tests/fuzz/fuzz_$name" "$corpus" "${seeds[@]}" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -max_len=16384 -print_final_stats=1 \
      $dict -artifact_prefix="$crashes/" >"$log" 2>&1; then
    local runs
    runs="$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')"
    echo "fuzz_$name: $runs runs in ${seconds} s, 0 crashes, corpus $(ls "$corpus" | wc -l) inputs"
  else
    echo "fuzz_$name: FAILED, input saved in $crashes; the end of its log:"
    tail -25 "$log"
    return 1
  fi
}

status=0
pids=()
for name in "${names[@]}"; do
  run_one "$name" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
