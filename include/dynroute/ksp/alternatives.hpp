// Alternatives that differ: up to k paths that do not share too much of each other, as a reusable
// query object.
//
// Contract
//   AlternativesQuery<G, Dist>::run(w, length, s, t, options) returns the shortest path first,
//   then further simple paths, each with pairwise similarity to every earlier one at most
//   options.theta, where similarity(p, q) = (length shared by p and q) / (length of the shorter of
//   p, q), measured with `length`: the definition of k shortest paths with limited overlap
//   (Chondrogiannis, Bouros, Gamper, Leser, VLDB J. 2020). Every result carries the pairwise
//   similarity matrix and each path's stretch (cost / cost of the shortest). The edge-to-segment
//   form run(w, length, sources, targets, options) answers the same from several sources with
//   start offsets to several targets with end offsets (see KShortestPathsQuery); filters remove
//   arcs and nodes as in Dijkstra. The query object owns all scratch (reverse tree, A* labels, arc
//   states, penalties, the kept paths) and resets it in O(touched); after a first query of a given
//   size it allocates nothing. The result is a view valid until the next query; alternatives()
//   is the owning one-line wrapper. Metric convention as in Dijkstra (passed per query).
//   Methods (one function each below):
//     exact_filter  the exact answer by definition: walk the k shortest simple paths in cost order
//                   and keep each one that is dissimilar enough to all kept so far. Stops after
//                   options.max_examined paths (budget_exhausted is then true and the result may
//                   hold fewer than k paths). On big graphs with many near-equal paths the budget
//                   runs out first.
//     esx           edge-subset exclusion (the ESX heuristic of the same paper): repeatedly take
//                   the shortest path of the graph minus excluded arcs; for every kept path it is
//                   too similar to, exclude the arcs they share in order of decreasing length
//                   until what stays shared would be at most theta (at least one arc, at most
//                   options.esx_batch), and search again. Every kept path, the shortest first, is
//                   excluded from in the same way at once (searching the unchanged graph would
//                   find it again), and every search stops at the stretch bound. A batch whose
//                   exclusion cuts s from t is put back and never excluded again (found by a
//                   depth-first check, tree arcs first, before searching: a failing A* would
//                   scan all that s reaches), and so are, from the start, the forced arcs out of
//                   s and into t.
//     penalty       after each search multiply the weight of every arc of the found path by
//                   (1 + options.penalty); keep the path if dissimilar enough. Stops early once
//                   one path has been found ceil(log(max_stretch) / log(1 + penalty)) + 1 times
//                   (by then a path avoiding all its arcs within the stretch bound would have
//                   come first).
//   ESX and penalty search with A* whose potential is the reverse shortest-path tree of the
//   original metric, grown from t only until s is settled (its radius bounds the rest): excluding
//   arcs or raising weights only lengthens paths, so the potential stays consistent, and each
//   search touches little more than the detour it finds. Similarity is kept incrementally (a bit
//   per kept path on each arc), never by re-sorting paths.
//   Results are deterministic. Paths longer than options.max_stretch times the shortest are never
//   returned (by any method). options.max_iterations bounds the searches of esx and penalty.
//   Checked: 1 <= k <= 64, 0 <= theta <= 1, penalty > 0, max_stretch >= 1, ids, weights, and
//   the length of every arc of a path it measures (finite, >= 0).
#pragma once

#include <optional>
#include <span>

#include "dynroute/ksp/alternatives_types.hpp"
#include "dynroute/ksp/detail/alternatives_engine.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/segment_graph.hpp"

namespace dynroute {

template <BidirectionalDigraph G, class Dist = double>
class AlternativesQuery {
  using Segment = SegmentGraph<G, Dist>;

 public:
  using distance_type = Dist;

  explicit AlternativesQuery(const G& g) : g_(&g), plain_(g) {}

  template <ArcWeights W, ArcWeights L, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  AlternativesView<Dist> run(const W& w, const L& length, NodeId s, NodeId t,
                             const AlternativesOptions& o, const AF& arc_ok = {},
                             const NF& node_ok = {}) {
    last_plain_ = false;  // until this query has run through
    detail::check_alternatives_options(o);
    const detail::AlternativesInputs<W, L, AF, NF> in{w, length, arc_ok, node_ok};
    const detail::KeptPaths<Dist>& kept = plain_.run(in, s, t, o);
    last_plain_ = true;
    return view(plain_, kept, nullptr, nullptr);
  }

  template <ArcWeights W, ArcWeights L, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  AlternativesView<Dist> run(const W& w, const L& length, std::span<const Endpoint<Dist>> sources,
                             std::span<const Endpoint<Dist>> targets, const AlternativesOptions& o,
                             const AF& arc_ok = {}, const NF& node_ok = {}) {
    last_plain_ = false;
    detail::check_alternatives_options(o);
    if (!segment_graph_) {
      segment_graph_.emplace(*g_);
      segment_.emplace(*segment_graph_);
    }
    Segment& sg = *segment_graph_;
    sg.assign(sources, targets);
    const SegmentWeights<G, Dist, W> sw{&sg, &w};
    const SegmentLengths<G, Dist, L> sl{&sg, &length};
    const SegmentArcFilter<G, Dist, const AF&> sa{&sg, arc_ok};
    const SegmentNodeFilter<G, Dist, const NF&> sn{&sg, node_ok};
    const detail::AlternativesInputs<decltype(sw), decltype(sl), decltype(sa), decltype(sn)> in{
        sw, sl, sa, sn};
    return view(*segment_, segment_->run(in, sg.super_source(), sg.super_target(), o), &sg,
                &detail::trim_segment<Dist, Segment>);
  }

  // The reverse shortest-path tree that the last run(w, length, s, t, ...) grew from t on w (ESX
  // and penalty; nullptr after exact_filter or the edge-to-segment form): exact distances to t
  // for its settled nodes, radius() a lower bound on every other's. Valid until the next query.
  const ReverseShortestPathTree<G, Dist>* reverse_tree() const noexcept {
    return last_plain_ ? plain_.tree() : nullptr;
  }

 private:
  template <class Engine>
  static AlternativesView<Dist> view(const Engine& engine, const detail::KeptPaths<Dist>& kept,
                                     const void* context,
                                     typename detail::PooledPaths<Dist>::TrimFn trim) {
    return AlternativesView<Dist>(
        detail::PooledPaths<Dist>(&kept.pool(), kept.ids(), context, trim), kept.stretch(),
        kept.similarity(), kept.stride(), engine.searches(), engine.budget_exhausted(),
        engine.nodes_touched());
  }

  const G* g_;
  detail::AlternativesEngine<G, Dist> plain_;
  std::optional<Segment> segment_graph_;  // made on the first edge-to-segment query
  std::optional<detail::AlternativesEngine<Segment, Dist>> segment_;
  bool last_plain_ = false;  // the last query was run(w, length, s, t, ...)
};

template <BidirectionalDigraph G, ArcWeights W, ArcWeights L>
Alternatives<distance_for_t<W>> alternatives(const G& g, const W& w, const L& length, NodeId s,
                                             NodeId t, const AlternativesOptions& options) {
  return AlternativesQuery<G, distance_for_t<W>>(g).run(w, length, s, t, options).to_owned();
}

template <BidirectionalDigraph G, ArcWeights W>
Alternatives<distance_for_t<W>> alternatives(const G& g, const W& w, NodeId s, NodeId t,
                                             const AlternativesOptions& options) {
  return alternatives(g, w, w, s, t, options);
}

}  // namespace dynroute
