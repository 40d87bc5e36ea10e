// k shortest simple paths that pass given arcs in a given order (the paper's "mandatory route").
//
// Contract
//   k_shortest_paths_through(g, w, s, mandatory, t, k) returns, in non-decreasing cost, the first
//   k simple s-t paths that use the arcs `mandatory[0], mandatory[1], ...` in that order (a
//   consecutive run of arcs is a road segment). Paths are in g's arc ids.
//   Method: the sub-searches s -> a1, a1 -> a2, ..., aL -> t are composed in one layered graph with
//   L + 1 copies of g: inside copy l every arc stays in copy l, except a(l+1), which climbs from
//   copy l to copy l + 1. Paths from (copy 0, s) to (copy L, t) are the paths through the mandatory
//   arcs in order; the layered k-shortest generator enumerates them in cost order and those that
//   visit a road node in two copies (a loop in g) are dropped. Exact; but since finding even one
//   simple path through two prescribed arcs is NP-hard in general, the number of dropped
//   layered paths is capped by max_examined (then budget_exhausted is set).
//   Checked: k >= 1; every mandatory arc id in range; ids; weights.
//   Complexity: O(L * (n + m)) to build the layered graph, then as k_shortest_paths on it.
#pragma once

#include <string>
#include <vector>

#include "dynroute/graph/static_digraph.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"

namespace dynroute {

template <class Dist>
struct ConstrainedKShortestPaths : KShortestPaths<Dist> {
  std::size_t examined = 0;  // layered paths looked at
  bool budget_exhausted = false;
};

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
ConstrainedKShortestPaths<distance_for_t<W>> k_shortest_paths_through(
    const G& g, const W& w, NodeId s, const std::vector<ArcId>& mandatory, NodeId t, std::size_t k,
    AF arc_ok = {}, NF node_ok = {}, std::size_t max_examined = 100000) {
  using Dist = distance_for_t<W>;
  if (k == 0) throw InvalidArgument("k_shortest_paths_through: k is 0; ask for at least one path");
  const std::size_t n = g.num_nodes(), m = g.num_arcs(), layers = mandatory.size() + 1;
  detail::check_node(s, n, "source");
  detail::check_node(t, n, "target");
  for (std::size_t i = 0; i < mandatory.size(); ++i) {
    if (!mandatory[i].valid() || mandatory[i].index() >= m) {
      throw InvalidArgument(
          "mandatory arc #" + std::to_string(i) + " (" +
          (mandatory[i].valid() ? std::to_string(mandatory[i].value()) : std::string("<invalid>")) +
          ") is out of range: the graph has " + std::to_string(m) + " arcs");
    }
  }
  // The layered graph; node (l, v) is l * n + v, and every layered arc remembers its original.
  std::vector<ArcEnds> arcs;
  std::vector<ArcId> original;
  arcs.reserve(layers * m);
  original.reserve(layers * m);
  auto lid = [n](std::size_t layer, NodeId v) {
    return NodeId(static_cast<std::uint32_t>(layer * n + v.index()));
  };
  for (std::size_t l = 0; l < layers; ++l) {
    for (std::uint32_t i = 0; i < m; ++i) {
      const ArcId a(i);
      const bool climbs = l + 1 < layers && a == mandatory[l];
      arcs.push_back({lid(l, g.tail(a)), lid(climbs ? l + 1 : l, g.head(a))});
      original.push_back(a);
    }
  }
  std::vector<ArcId> where;
  const StaticDigraph lg(layers * n, arcs, &where);
  ArcArray<ArcId> orig(arcs.size());
  for (std::size_t i = 0; i < arcs.size(); ++i) orig[where[i]] = original[i];
  auto lw = [&](ArcId la) { return w(orig[la]); };
  auto larc_ok = [&](ArcId la) { return arc_ok(orig[la]); };
  auto lnode_ok = [&](NodeId lv) {
    return node_ok(NodeId(static_cast<std::uint32_t>(lv.index() % n)));
  };

  ConstrainedKShortestPaths<Dist> out;
  // Simplicity is judged on road nodes, so no prefix visits a road node in two copies.
  auto road_node = [n](NodeId lv) { return static_cast<std::uint32_t>(lv.index() % n); };
  KShortestPathsGenerator<StaticDigraph, decltype(lw), decltype(larc_ok), decltype(lnode_ok),
                          decltype(road_node)>
      gen(lg, lw, lid(0, s), lid(layers - 1, t), larc_ok, lnode_ok, road_node, n);
  std::vector<std::uint32_t> seen(n, 0);
  std::uint32_t stamp = 0;
  while (out.paths.size() < k) {
    if (out.examined >= max_examined) {
      out.budget_exhausted = true;
      break;
    }
    auto lp = gen.next();
    if (!lp) break;
    ++out.examined;
    ++stamp;
    Path<Dist> p;
    p.cost = lp->cost;
    bool simple = true;
    for (NodeId lv : lp->nodes) {
      const NodeId v(static_cast<std::uint32_t>(lv.index() % n));
      if (seen[v.index()] == stamp) {
        simple = false;
        break;
      }
      seen[v.index()] = stamp;
      p.nodes.push_back(v);
    }
    if (!simple) continue;
    for (ArcId la : lp->arcs) p.arcs.push_back(orig[la]);
    out.costs.push_back(p.cost);
    out.paths.push_back(std::move(p));
  }
  return out;
}

}  // namespace dynroute
