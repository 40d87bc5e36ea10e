// Dijkstra: single-source shortest paths as a reusable query object.
//
// Contract
//   Computes exact shortest-path distances over a Digraph and an ArcWeights metric.
//   run(w, s, t) stops as soon as t is settled; grow_tree(w, s) settles everything reachable (or
//   everything within `bound`). run(w, sources, targets) is the edge-to-segment query: several
//   sources, each with a start offset (the cost already spent there), to the cheapest of several
//   targets counting each target's end offset (the cost still to come there); it stops once the
//   next distance reaches the best total found (offsets >= 0 make that exact).
//   Metric convention (the same in every query type of search/ and ksp/): the query object is
//   bound to a topology only; the metric and the filters are passed with each query, because a
//   navigator's travel times change between queries while the road graph does not. Dist is the
//   distance type (default double; distance_for_t<W> gives the library's rule for a metric W).
//   Arc and node filters remove parts of the graph for one query: an arc whose filter says false
//   is never relaxed; a node whose filter says false is never entered (sources are exempt, so a
//   forbidden target is unreachable; in a query with several sources, a path may pass a source).
//   Checked (InvalidArgument): ids in range; offsets >= 0 and finite, no node listed twice among
//   the sources or among the targets; every weight the search reads is >= 0 and not NaN (negative
//   or NaN throws, naming the arc and value). An arc weighted +infinity is unusable. Not checked:
//   that the metric covers every arc id (an ArcArray must have num_arcs() entries). Ties: equal
//   keys are settled in increasing node id, so results are deterministic. Complexity: O((m' + n')
//   log n') for the n' nodes and m' arcs touched; the query object keeps its arrays between queries
//   and resets them in O(n'), never O(n); after the first query no query allocates (path_to(v, out)
//   reuses out's memory). Reference: E. W. Dijkstra, "A note on two problems in connexion with
//   graphs", 1959.
#pragma once

#include <optional>
#include <span>
#include <tuple>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

template <Digraph G, class Dist = double>
class Dijkstra {
 public:
  using distance_type = Dist;

  // Allocates the scratch arrays once, here, so queries never allocate them.
  explicit Dijkstra(const G& g) : g_(&g) {
    labels_.prepare(g.num_nodes());
    heap_.reserve(g.num_nodes());
  }

  // Searches from s until t is settled; returns whether t is reachable.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  bool run(const W& w, NodeId s, NodeId t, const AF& arc_ok = {}, const NF& node_ok = {}) {
    target_ = NodeId::invalid();  // also if the ids below are bad
    detail::check_node(s, g_->num_nodes(), "source");
    detail::check_node(t, g_->num_nodes(), "target");
    detail::begin_search(*g_, labels_, heap_);
    labels_.set(s, Dist(0), ArcId::invalid());
    heap_.push(Dist(0), s);
    detail::settle_until(*g_, labels_, heap_, w, arc_ok, node_ok, detail::ZeroPotential{},
                         [t](NodeId u, Dist) { return u == t; });
    if (!labels_.reached(t)) return false;  // reached when the loop ends: settled
    target_ = t;
    target_cost_ = labels_.dist(t);
    return true;
  }

  // The edge-to-segment query: from any source (with its start offset) to the target of least
  // total cost (with its end offset). Returns whether a target is reachable; target() names it.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  bool run(const W& w, std::span<const Endpoint<Dist>> sources,
           std::span<const Endpoint<Dist>> targets, const AF& arc_ok = {}, const NF& node_ok = {}) {
    target_ = NodeId::invalid();  // also if the endpoints below throw
    detail::begin_search(*g_, labels_, heap_);
    sources_.assign(sources, g_->num_nodes(), "source");
    targets_.assign(targets, g_->num_nodes(), "target");
    for (NodeId v : sources_.nodes()) {
      labels_.set(v, sources_.offset(v), ArcId::invalid());
      heap_.push(sources_.offset(v), v);
    }
    // Sources are exempt from the node filter, also when a path passes through one.
    auto allowed = [&](NodeId v) { return sources_.contains(v) || node_ok(v); };
    std::tie(target_, target_cost_) = detail::settle_to_targets(
        *g_, labels_, heap_, w, targets_, arc_ok, allowed, detail::ZeroPotential{});
    return target_.valid();
  }

  // Settles every node reachable from s whose distance is <= bound.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  void grow_tree(const W& w, NodeId s, const AF& arc_ok = {}, const NF& node_ok = {},
                 Dist bound = detail::infinity<Dist>()) {
    target_ = NodeId::invalid();
    detail::label_setting(*g_, labels_, heap_, w, s, NodeId::invalid(), arc_ok, node_ok,
                          detail::ZeroPotential{}, bound);
  }

  // The shortest s-t path, or nullopt if t is unreachable.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<Dist>> shortest_path(const W& w, NodeId s, NodeId t, const AF& arc_ok = {},
                                          const NF& node_ok = {}) {
    if (!run(w, s, t, arc_ok, node_ok)) return std::nullopt;
    return path();
  }

  // The cheapest path from a source to a target (offsets included in its cost), or nullopt.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<Dist>> shortest_path(const W& w, std::span<const Endpoint<Dist>> sources,
                                          std::span<const Endpoint<Dist>> targets,
                                          const AF& arc_ok = {}, const NF& node_ok = {}) {
    if (!run(w, sources, targets, arc_ok, node_ok)) return std::nullopt;
    return path();
  }

  // The target the last run() reached (invalid if none) and the path to it, with its total cost.
  NodeId target() const noexcept { return target_; }
  Dist target_cost() const noexcept { return target_cost_; }
  Path<Dist> path() const {
    Path<Dist> p;
    path(p);
    return p;
  }
  void path(Path<Dist>& out) const {
    if (!target_.valid()) throw InvalidArgument("the last search reached no target");
    detail::extract_path(*g_, labels_, target_, out);
    out.cost = target_cost_;
  }

  // Results of the last query. After run(), only the target's label is guaranteed final; after
  // grow_tree(), every reached node's label is.
  bool reached(NodeId v) const noexcept { return labels_.size() > v.index() && labels_.reached(v); }
  Dist distance(NodeId v) const noexcept {
    return reached(v) ? labels_.dist(v) : detail::infinity<Dist>();
  }
  ArcId parent_arc(NodeId v) const noexcept {
    return reached(v) ? labels_.parent(v) : ArcId::invalid();
  }
  Path<Dist> path_to(NodeId v) const {
    Path<Dist> p;
    path_to(v, p);
    return p;
  }
  void path_to(NodeId v, Path<Dist>& out) const {
    detail::check_node(v, g_->num_nodes(), "path end");
    if (!reached(v)) {
      throw InvalidArgument("node " + to_string(v) + " was not reached by the last search");
    }
    detail::extract_path(*g_, labels_, v, out);
  }
  // Nodes whose labels the last query set, in the order they were first reached.
  const std::vector<NodeId>& touched_nodes() const noexcept { return labels_.touched(); }
  const G& graph() const noexcept { return *g_; }

 private:
  const G* g_;
  detail::Labels<Dist> labels_;
  detail::LazyHeap<Dist> heap_;
  detail::EndpointSet<Dist> sources_, targets_;
  NodeId target_ = NodeId::invalid();
  Dist target_cost_{};
};

// One-off convenience: builds a query object for a single search.
template <Digraph G, ArcWeights W, class Dist = distance_for_t<W>>
std::optional<Path<Dist>> shortest_path(const G& g, const W& w, NodeId s, NodeId t) {
  Dijkstra<G, Dist> q(g);
  return q.shortest_path(w, s, t);
}

}  // namespace dynroute
