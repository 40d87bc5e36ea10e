// Must NOT compile: a metric must be callable with an ArcId and return a number. A weight array
// indexed by NodeId is a classic slip that the strong ids and the ArcWeights concept catch.
// With -DDYNROUTE_CONTROL it uses an ArcArray and must compile.
#include "dynroute/io/grid.hpp"
#include "dynroute/search/dijkstra.hpp"

int main() {
  const auto wg = dynroute::io::make_grid(2, 2);
  dynroute::Dijkstra<dynroute::StaticDigraph> q(wg.graph);
#ifdef DYNROUTE_CONTROL
  const dynroute::ArcArray<double> w(wg.graph.num_arcs(), 1.0);
#else
  const dynroute::NodeArray<double> w(wg.graph.num_nodes(), 1.0);
#endif
  (void)q.shortest_path(w, dynroute::NodeId(0), dynroute::NodeId(3));
}
