// The small SUMO net the demand and edgeData harnesses read against (tests/scripts/tiny.net.xml,
// whose path CMake passes as DYNROUTE_FUZZ_NET), parsed once per process.
#pragma once

#include "dynroute/io/sumo_net.hpp"

namespace dynroute::fuzz {

inline const road::RoadNetwork& fixture_net() {
  static const road::RoadNetwork net = io::read_sumo_net(DYNROUTE_FUZZ_NET);
  return net;
}

}  // namespace dynroute::fuzz
