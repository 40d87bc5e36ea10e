// Must NOT compile: a time-dependent metric must be callable with an ArcId and an entry time. A
// static metric (an ArcArray) passed where durations are expected is caught by ArcDurations.
// With -DDYNROUTE_CONTROL it passes a duration function and must compile.
#include "dynroute/io/grid.hpp"
#include "dynroute/search/time_dependent.hpp"

int main() {
  const auto wg = dynroute::io::make_grid(2, 2);
  dynroute::TimeDependentDijkstra<dynroute::StaticDigraph> q(wg.graph);
#ifdef DYNROUTE_CONTROL
  const auto w = [](dynroute::ArcId, double entry) { return entry < 10 ? 1.0 : 2.0; };
#else
  const dynroute::ArcArray<double> w(wg.graph.num_arcs(), 1.0);
#endif
  (void)q.run(w, dynroute::NodeId(0), dynroute::NodeId(3), 0.0);
}
