// A topology with one metric beside it: what the file readers and the grid generator return.
#pragma once

#include <vector>

#include "dynroute/core/ids.hpp"
#include "dynroute/graph/static_digraph.hpp"

namespace dynroute {

template <class W>
struct WeightedGraph {
  StaticDigraph graph;
  ArcArray<W> weight;
};

// Build a WeightedGraph from parallel lists (arc i = arcs[i] with weights[i]).
template <class W>
WeightedGraph<W> make_weighted_graph(std::size_t num_nodes, std::span<const ArcEnds> arcs,
                                     std::span<const W> weights) {
  if (arcs.size() != weights.size()) {
    throw InvalidArgument("make_weighted_graph: " + std::to_string(arcs.size()) + " arcs but " +
                          std::to_string(weights.size()) + " weights");
  }
  std::vector<ArcId> arc_of_input;
  WeightedGraph<W> out{StaticDigraph(num_nodes, arcs, &arc_of_input), ArcArray<W>(arcs.size())};
  for (std::size_t i = 0; i < arcs.size(); ++i) out.weight[arc_of_input[i]] = weights[i];
  return out;
}

}  // namespace dynroute
