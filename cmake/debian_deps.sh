# Sourced by examples/run_demo.sh, tests/run_tests.sh and tests/fuzz/run_fuzzers.sh: installs, with
# apt on Debian bookworm, the packages dynroute uses. Skips apt if all are present.
DYNROUTE_DEBIAN_PACKAGES=(
  g++ cmake ninja-build pkg-config python3 xz-utils clang-format ca-certificates
  libeigen3-dev doctest-dev libbenchmark-dev libpugixml-dev zlib1g-dev liblzma-dev
  libcli11-dev nlohmann-json3-dev libcpp-httplib-dev libboost-graph-dev python3-matplotlib
  libigraph-dev libarpack2-dev libglpk-dev libplfit-dev libblas-dev liblapack-dev libgmp-dev
  sumo sumo-tools universal-ctags git pybind11-dev python3-dev python3-numpy python3-pytest
  python3-venv python3-pip python3-setuptools
)
# The fuzzers' compiler and runtime (tests/fuzz/run_fuzzers.sh), not needed by the main job.
DYNROUTE_FUZZ_PACKAGES=(clang libclang-rt-14-dev libfuzzer-14-dev)

dynroute_install_debian_deps() {
  dynroute_install_packages "${DYNROUTE_DEBIAN_PACKAGES[@]}"
}

dynroute_install_fuzz_deps() {
  dynroute_install_packages "${DYNROUTE_FUZZ_PACKAGES[@]}"
}

# Installs, with apt, those of the given packages that are missing.
dynroute_install_packages() {
  local missing=()
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  echo "dynroute: installing ${missing[*]}" >&2
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo="sudo"
    else
      echo "dynroute: need root (or sudo) to apt-get install: ${missing[*]}" >&2
      return 1
    fi
  fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
}

# SUMO needs SUMO_HOME in every process that starts it (Debian sets it only for login shells).
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
