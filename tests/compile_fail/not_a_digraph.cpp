// Must NOT compile: a type without head()/tail()/out_arcs() is not a Digraph, and Dijkstra says so
// through the concept (ctest checks that the compiler names `Digraph`). With
// -DDYNROUTE_CONTROL the same file uses a real graph and must compile, so the failure above is the
// concept's doing and not a typo.
#include "dynroute/graph/static_digraph.hpp"
#include "dynroute/search/dijkstra.hpp"

struct NotAGraph {
  std::size_t num_nodes() const { return 0; }
  std::size_t num_arcs() const { return 0; }
};

int main() {
#ifdef DYNROUTE_CONTROL
  const dynroute::StaticDigraph g;
  dynroute::Dijkstra<dynroute::StaticDigraph> q(g);
#else
  const NotAGraph g;
  dynroute::Dijkstra<NotAGraph> q(g);
#endif
  (void)q;
}
