// The driver over libsumo.
#include <libsumo/libsumo.h>

#include "sumo/backends.hpp"

namespace sumo_driver {

namespace {

struct Api {
  using Simulation = libsumo::Simulation;
  using Vehicle = libsumo::Vehicle;
  using Edge = libsumo::Edge;
  using Lane = libsumo::Lane;
  using TrafficLight = libsumo::TrafficLight;
  using Error = libsumo::TraCIException;  // both throw the same type
  using Fatal = libsumo::FatalTraCIError;
};

}  // namespace

DriveResult drive_libsumo(const road::RoadNetwork& net, const road::TurnGraph& tg,
                          const DriveOptions& o, bool terminal) {
  return drive<Api>(net, tg, o, terminal);
}

}  // namespace sumo_driver
