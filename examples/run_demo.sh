#!/usr/bin/env bash
# The main job of the README. On a fresh Debian bookworm (as root, or with sudo) it installs what it
# needs, builds dynroute's tools and runs them on data they generate themselves (no downloads).
# For now (before the navigator and the SUMO comparison exist) that is dynroute-ksp on the generated
# 300 x 300 grid with splitmix weights: the 10 shortest simple paths between opposite corners.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/cmake/debian_deps.sh"
dynroute_install_debian_deps

build="$root/build/demo"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDYNROUTE_BUILD_TESTS=OFF \
  -DDYNROUTE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target dynroute-ksp -j "$(nproc 2>/dev/null || echo 2)"
"$build/examples/dynroute-ksp" --grid 300x300 --from 0 --to 89999 -k 10 "$@"
