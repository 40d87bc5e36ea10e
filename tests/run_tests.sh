#!/usr/bin/env bash
# The test command of the README. On a fresh Debian bookworm (as root, or with sudo) it installs what
# the tests need, then builds with -Wall -Wextra -Wpedantic -Werror and runs every test, then does the
# same again under AddressSanitizer + UndefinedBehaviorSanitizer (at -Og: a third less to compile
# than -O1; the tests whose outcome does not depend on the flags run in the first pass only).
#   bash tests/run_tests.sh            # both passes
#   DYNROUTE_SKIP_SANITIZERS=1 bash tests/run_tests.sh   # the first pass only
# Between the two passes each libFuzzer harness runs DYNROUTE_FUZZ_SECONDS (default 2: the corpus replayed under the sanitizers, then 2 s of fuzzing; 0 skips).
# Tests that read ../shared are skipped when it is absent, and fail under CI=true.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/cmake/debian_deps.sh"
dynroute_install_debian_deps
# Node 20 and the pinned npm packages of the local LLM server (examples/llm/serve) for its tests.
source "$root/examples/llm/node_env.sh"
dynroute_llm_setup

jobs="$(nproc 2>/dev/null || echo 2)"
started="$(date +%s)"
# "== what (minute:second since the start)": where the time goes, in every log.
phase() { local s=$(($(date +%s) - started)); printf '== dynroute: %s (%d:%02d)\n' "$1" $((s / 60)) $((s % 60)); }
# The Python module is built for, and its tests run with, the interpreter apt put numpy, pytest and
# sumolib into (a python3 earlier on PATH, e.g. pyenv's, would lack them).
python="$(command -v /usr/bin/python3 || command -v python3)"
build_and_test() {
  local dir="$1"
  shift
  cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDYNROUTE_WERROR=ON \
    "-DPython3_EXECUTABLE=$python" "$@"
  phase "building $(basename "$dir")"
  cmake --build "$dir" -j "$jobs"
  phase "testing $(basename "$dir")"
  ctest --test-dir "$dir" --output-on-failure -j "$jobs"
}

fuzz_seconds="${DYNROUTE_FUZZ_SECONDS:-2}"
# The fuzzing step replays every corpus under the sanitizers: the first pass then needs no replays.
replay=ON
[ "$fuzz_seconds" != "0" ] && replay=OFF
phase "warnings as errors"
build_and_test "$root/build/werror" "-DDYNROUTE_FUZZ_REPLAY=$replay"
if [ -f "$root/build/werror/tests/llm_server/summary.txt" ]; then
  phase "the LLM policy against the local model (tests/scripts/llm_server.py)"
  cat "$root/build/werror/tests/llm_server/summary.txt"
fi
if [ "$fuzz_seconds" != "0" ]; then
  phase "fuzzing, ${fuzz_seconds} s per harness (tests/fuzz/run_fuzzers.sh)"
  bash "$root/tests/fuzz/run_fuzzers.sh" "$fuzz_seconds"
fi
if [ "${DYNROUTE_SKIP_SANITIZERS:-0}" != "1" ]; then
  phase "AddressSanitizer + UndefinedBehaviorSanitizer"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    build_and_test "$root/build/sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-Og -g1 -DNDEBUG" -DDYNROUTE_SANITIZE=ON \
    -DDYNROUTE_BUILD_BENCHMARKS=OFF -DDYNROUTE_BUILD_PYTHON=OFF
fi
phase "done"
