// A consumer of dynroute: shortest path on a generated grid, and the SUMO reader on a tiny net.
#include <dynroute/dynroute.hpp>
#include <dynroute/io/sumo_net.hpp>

#include <iostream>

int main() {
  const auto grid = dynroute::make_grid(30, 30);
  dynroute::Dijkstra<dynroute::StaticDigraph, std::int64_t> search(grid.graph);
  const auto path = search.shortest_path(grid.weight, dynroute::NodeId(0), dynroute::NodeId(899));
  if (!path) return 1;
  const auto net = dynroute::io::parse_sumo_net(
      "<net><junction id='a' x='0' y='0'/><junction id='b' x='9' y='0'/>"
      "<edge id='e' from='a' to='b'><lane id='e_0' index='0' speed='10' length='9'/></edge></net>",
      "inline");
  std::cout << "dynroute " << dynroute::version_major << "." << dynroute::version_minor
            << ": grid cost " << path->cost << ", " << net.edges.size() << " SUMO edge\n";
  return net.edges.size() == 1 ? 0 : 1;
}
