// What a simulator reports about one edge over one observation interval: the input of both the
// travel-time model and the Markov edge-state estimator.
#pragma once

#include <cmath>
#include <string>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"

namespace dynroute::traffic {

// Negative means "not known". A measured travel time wins over a speed wherever both are given.
struct EdgeObservation {
  double mean_speed = -1;   // m/s
  double vehicles = -1;     // vehicles on the edge
  double travel_time = -1;  // s, measured (e.g. SUMO's edge travel time)
  double entered = -1;      // vehicles that entered the edge in the interval
};

// Throws InvalidArgument, naming `who`, the edge, the field and its value, unless every field of
// the observation is finite.
inline void check_observation(const EdgeObservation& obs, const char* who, NodeId edge) {
  const struct {
    const char* name;
    double value;
  } fields[] = {{"mean_speed", obs.mean_speed},
                {"vehicles", obs.vehicles},
                {"travel_time", obs.travel_time},
                {"entered", obs.entered}};
  for (const auto& f : fields) {
    if (std::isfinite(f.value)) continue;
    throw InvalidArgument(std::string(who) + ": edge " + to_string(edge) + " has " + f.name + " " +
                          (std::isnan(f.value) ? "NaN" : std::to_string(f.value)) +
                          "; observations must be finite (negative: not known)");
  }
}

}  // namespace dynroute::traffic
