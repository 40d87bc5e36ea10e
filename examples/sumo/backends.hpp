// The two SUMO connections behind one interface: libsumo (SUMO in this process) and libtraci (TCP
// to a sumo process). Each lives in its own translation unit, since both headers declare the same
// classes under different namespaces through one macro.
#pragma once

#include "sumo/driver.hpp"

namespace sumo_driver {

DriveResult drive_libsumo(const road::RoadNetwork& net, const road::TurnGraph& tg,
                          const DriveOptions& o, bool terminal);
DriveResult drive_libtraci(const road::RoadNetwork& net, const road::TurnGraph& tg,
                           const DriveOptions& o, bool terminal);

}  // namespace sumo_driver
