// Must NOT compile: a simulator that cannot take a route (no set_route) is not a TrafficSimulator,
// and a function constrained on the concept rejects it by name. With -DDYNROUTE_CONTROL the type
// has every member and it must compile.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dynroute/navigate/simulator.hpp"

using namespace dynroute;

struct ReadOnlySimulator {
  double time() const { return 0; }
  double step_length() const { return 1; }
  std::vector<std::string> departed() const { return {}; }
  std::vector<std::string> arrived() const { return {}; }
  std::vector<std::string> vanished() const { return {}; }
  std::optional<navigate::VehiclePosition> position(const std::string&) const { return {}; }
  traffic::EdgeObservation observe(NodeId) const { return {}; }
  std::optional<double> signal_wait(ArcId) const { return {}; }
#ifdef DYNROUTE_CONTROL
  bool set_route(const std::string&, std::span<const NodeId>) { return true; }
#endif
};

template <navigate::TrafficSimulator S>
void drive(S& sim) {
  (void)sim.time();
}

int main() {
  ReadOnlySimulator sim;
  drive(sim);
}
