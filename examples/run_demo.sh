#!/usr/bin/env bash
# The main job of the README. On a fresh Debian bookworm (as root, or with sudo) it installs what it
# needs, builds dynroute-sumo and runs it on the paper's Manhattan grid, which it generates itself
# with SUMO's tools (no downloads, no data files): SUMO's static routes, SUMO's own rerouting device,
# and dynroute's Bayesian navigator, each for the same 30 % of the vehicles (seed 1). Then it prints
# the three side by side, writes the bar chart and the map of where the navigator's vehicles spent
# more or less time than on their static routes, and shows three decisions' rationales.
#   bash examples/run_demo.sh [--seed N] [--penetration P]    (extra options go to every run)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/cmake/debian_deps.sh"
dynroute_install_debian_deps

build="$root/build/demo"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDYNROUTE_BUILD_TESTS=OFF \
  -DDYNROUTE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target dynroute-sumo -j "$(nproc 2>/dev/null || echo 2)"
sim="$build/examples/dynroute-sumo"
runs="$build/runs"
rm -rf "$runs"
for policy in static sumo-rerouting bayes; do
  echo "== $policy"
  "$sim" --scenario manhattan --policy "$policy" --penetration 0.3 --seed 1 --out "$runs/$policy" "$@"
done
echo "== comparison"
"$sim" compare "$runs/static" "$runs/sumo-rerouting" "$runs/bayes" --chart "$runs/comparison.png" \
  --map "$runs/map.png"
