// The driver over libtraci.
#include <libsumo/libtraci.h>

#include "sumo/backends.hpp"

namespace sumo_driver {

namespace {

struct Api {
  using Simulation = libtraci::Simulation;
  using Vehicle = libtraci::Vehicle;
  using Edge = libtraci::Edge;
  using Lane = libtraci::Lane;
  using TrafficLight = libtraci::TrafficLight;
  using Error = libsumo::TraCIException;  // both throw the same types
  using Fatal = libsumo::FatalTraCIError;
};

}  // namespace

DriveResult drive_libtraci(const road::RoadNetwork& net, const road::TurnGraph& tg,
                           const DriveOptions& o, bool terminal) {
  return drive<Api>(net, tg, o, terminal);
}

}  // namespace sumo_driver
