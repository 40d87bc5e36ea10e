// What a simulator reports about one edge over one observation interval: the input of both the
// travel-time model and the Markov edge-state estimator.
#pragma once

namespace dynroute::traffic {

// Negative means "not known". A measured travel time wins over a speed wherever both are given.
struct EdgeObservation {
  double mean_speed = -1;   // m/s
  double vehicles = -1;     // vehicles on the edge
  double travel_time = -1;  // s, measured (e.g. SUMO's edge travel time)
  double entered = -1;      // vehicles that entered the edge in the interval
};

}  // namespace dynroute::traffic
