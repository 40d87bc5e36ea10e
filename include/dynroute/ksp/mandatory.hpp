// k shortest simple paths that pass given arcs, or given nodes, in a given order (the paper's
// "mandatory route"; in a SUMO turn graph a mandatory edge is a node).
//
// Contract
//   k_shortest_paths_through(g, w, s, mandatory_arcs, t, k) returns, in non-decreasing cost, the
//   first k simple s-t paths that use the arcs mandatory[0], mandatory[1], ... in that order (a
//   consecutive run of arcs is a road segment). k_shortest_paths_through_nodes(g, w, s,
//   mandatory_nodes, t, k) is the same for nodes: the path visits them in that order (s and t may
//   be among them: s counts as visited at the start, t at the end). Paths are in g's ids.
//   Method: the sub-searches s -> m1, m1 -> m2, ..., mL -> t are composed in one layered graph with
//   L + 1 copies of g: inside copy l every arc stays in copy l, except those that reach the next
//   mandatory element (the arc m(l+1) itself, or the arcs into node m(l+1)), which climb from copy
//   l to copy l + 1. Paths from (copy 0, s) to (copy L, t) are the paths through the mandatory
//   elements in order; the layered k-shortest generator enumerates them in cost order and those
//   that visit a road node in two copies (a loop in g) are dropped. Exact; but since finding even
//   one simple path through two prescribed arcs is NP-hard in general, the number of dropped
//   layered paths is capped by max_examined (then budget_exhausted is set).
//   Metric convention as in Dijkstra (passed with the call). Checked: k >= 1; every mandatory id
//   in range; ids; weights.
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

namespace detail {

template <class Id>
void check_mandatory(const std::vector<Id>& mandatory, std::size_t count, const char* what) {
  for (std::size_t i = 0; i < mandatory.size(); ++i) {
    if (!mandatory[i].valid() || mandatory[i].index() >= count) {
      throw InvalidArgument(std::string("mandatory ") + what + " #" + std::to_string(i) + " (" +
                            to_string(mandatory[i]) + ") is out of range: the graph has " +
                            std::to_string(count) + " " + what + "s");
    }
  }
}

// L + 1 copies of g; climbs(a, l) says whether arc a leads from copy l to copy l + 1. Node (l, v)
// is l * n + v; original[la] is the arc of g that layered arc la copies.
struct LayeredGraph {
  StaticDigraph graph;
  ArcArray<ArcId> original;
  std::size_t n = 0;
  NodeId node(std::size_t layer, NodeId v) const {
    return NodeId(static_cast<std::uint32_t>(layer * n + v.index()));
  }
};

template <BidirectionalDigraph G, class Climbs>
LayeredGraph build_layers(const G& g, std::size_t layers, const Climbs& climbs) {
  LayeredGraph out;
  out.n = g.num_nodes();
  const std::size_t m = g.num_arcs();
  std::vector<ArcEnds> arcs;
  std::vector<ArcId> original;
  arcs.reserve(layers * m);
  original.reserve(layers * m);
  for (std::size_t l = 0; l < layers; ++l) {
    for (std::uint32_t i = 0; i < m; ++i) {
      const ArcId a(i);
      const bool up = l + 1 < layers && climbs(a, l);
      arcs.push_back({out.node(l, g.tail(a)), out.node(up ? l + 1 : l, g.head(a))});
      original.push_back(a);
    }
  }
  std::vector<ArcId> where;
  out.graph = StaticDigraph(layers * out.n, arcs, &where);
  out.original = ArcArray<ArcId>(arcs.size());
  for (std::size_t i = 0; i < arcs.size(); ++i) out.original[where[i]] = original[i];
  return out;
}

// The first k layered paths from (first_layer, s) to (last layer, t) that are simple in g.
template <class W, class AF, class NF>
ConstrainedKShortestPaths<distance_for_t<W>> simple_layered_paths(
    const LayeredGraph& lg, const W& w, NodeId s, std::size_t first_layer, NodeId t,
    std::size_t layers, std::size_t k, const AF& arc_ok, const NF& node_ok,
    std::size_t max_examined) {
  using Dist = distance_for_t<W>;
  const std::size_t n = lg.n;
  auto layered_weight = [&](ArcId la) { return w(lg.original[la]); };
  auto layered_arc_ok = [&](ArcId la) { return arc_ok(lg.original[la]); };
  auto road_node = [n](NodeId lv) { return static_cast<std::uint32_t>(lv.index() % n); };
  auto layered_node_ok = [&](NodeId lv) { return node_ok(NodeId(road_node(lv))); };
  ConstrainedKShortestPaths<Dist> out;
  // Simplicity is judged on road nodes, so no prefix visits a road node in two copies.
  KShortestPathsGenerator<StaticDigraph, decltype(layered_weight), decltype(layered_arc_ok),
                          decltype(layered_node_ok), decltype(road_node)>
      gen(lg.graph, layered_weight, lg.node(first_layer, s), lg.node(layers - 1, t), layered_arc_ok,
          layered_node_ok, road_node, n);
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
      const NodeId v(road_node(lv));
      if (seen[v.index()] == stamp) {
        simple = false;
        break;
      }
      seen[v.index()] = stamp;
      p.nodes.push_back(v);
    }
    if (!simple) continue;
    for (ArcId la : lp->arcs) p.arcs.push_back(lg.original[la]);
    out.costs.push_back(p.cost);
    out.paths.push_back(std::move(p));
  }
  return out;
}

}  // namespace detail

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
ConstrainedKShortestPaths<distance_for_t<W>> k_shortest_paths_through(
    const G& g, const W& w, NodeId s, const std::vector<ArcId>& mandatory, NodeId t, std::size_t k,
    AF arc_ok = {}, NF node_ok = {}, std::size_t max_examined = 100000) {
  if (k == 0) throw InvalidArgument("k_shortest_paths_through: k is 0; ask for at least one path");
  detail::check_node(s, g.num_nodes(), "source");
  detail::check_node(t, g.num_nodes(), "target");
  detail::check_mandatory(mandatory, g.num_arcs(), "arc");
  const std::size_t layers = mandatory.size() + 1;
  const auto lg = detail::build_layers(
      g, layers, [&](ArcId a, std::size_t layer) { return a == mandatory[layer]; });
  return detail::simple_layered_paths(lg, w, s, 0, t, layers, k, arc_ok, node_ok, max_examined);
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
ConstrainedKShortestPaths<distance_for_t<W>> k_shortest_paths_through_nodes(
    const G& g, const W& w, NodeId s, const std::vector<NodeId>& mandatory, NodeId t, std::size_t k,
    AF arc_ok = {}, NF node_ok = {}, std::size_t max_examined = 100000) {
  if (k == 0) {
    throw InvalidArgument("k_shortest_paths_through_nodes: k is 0; ask for at least one path");
  }
  detail::check_node(s, g.num_nodes(), "source");
  detail::check_node(t, g.num_nodes(), "target");
  detail::check_mandatory(mandatory, g.num_nodes(), "node");
  const std::size_t layers = mandatory.size() + 1;
  // The path visits s first, so s may be the first mandatory node (only the first: a simple
  // path cannot come back to it).
  const std::size_t first_layer = !mandatory.empty() && mandatory.front() == s ? 1 : 0;
  const auto lg = detail::build_layers(
      g, layers, [&](ArcId a, std::size_t layer) { return g.head(a) == mandatory[layer]; });
  return detail::simple_layered_paths(lg, w, s, first_layer, t, layers, k, arc_ok, node_ok,
                                      max_examined);
}

}  // namespace dynroute
