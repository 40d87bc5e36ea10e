// Exact k shortest simple (loopless) paths: Yen's problem, solved with a reverse shortest-path
// tree and lazily resolved sidetracks, as a reusable query object.
//
// Contract
//   KShortestPathsQuery<G, Dist> is bound to a BidirectionalDigraph and owns every scratch array
//   (reverse tree, marks, heaps, the pool the paths live in). run(w, s, t, k) returns the first k
//   simple s-t paths in non-decreasing cost (fewer if there are fewer); enumerate(w, s, t) returns
//   a lazy enumeration whose next() yields them one at a time until there are no more. Both also
//   take several sources and targets with offsets (the edge-to-segment query: a vehicle part-way
//   along its edge, a target that is any edge of a segment): the simple paths from some source to
//   some target, of cost start offset + path + end offset, computed on SegmentGraph (a super source
//   and a super target joined to the endpoints), so a path may pass other endpoints.
//   Results are views into the query object (PathView): valid until its next query. A reset costs
//   O(what the previous query touched); after a first query of a given size, queries allocate
//   nothing. k_shortest_paths() and KShortestPathsGenerator are one-line owning wrappers.
//   Metric convention as in Dijkstra: the metric and filters are passed with each query, never
//   bound at construction; an enumeration keeps a reference to the metric, which must outlive it.
//   Dist defaults to double; the free functions use distance_for_t<W>.
//   A path is a sequence of arcs, so parallel arcs give distinct paths. Filters remove arcs and
//   nodes as in Dijkstra (sources are exempt from the node filter; a forbidden target means no
//   path). s == t yields the single path [s] of cost 0. k == 1 in run() costs one forward Dijkstra
//   (with ties, it may return another path of the same cost than enumerate()'s first).
//   Order among equal costs (fixed for given graph, weights, s and t): a path is never reported
//   before the path it deviates from; among the paths ready at the same time the one with the
//   lexicographically smaller node sequence (then arc-id sequence) comes first.
//   Checked (InvalidArgument): k >= 1; ids in range; offsets; weights >= 0 and not NaN (every arc
//   a search reads).
//   Method (our own implementation of published ideas):
//     1. a forward Dijkstra from s to t gives d_s(v) for the nodes it settles and D = dist(s, t);
//        then a backward search from t, A* on the transpose with the potential min(d_s(v), D),
//        gives d(v) = dist(v, t) and a shortest tree path for every v it settles (the reverse
//        SPT of Martins & Pascoal 2003 and of SB/SB* by Kurz & Mutzel 2016). Guided so, it
//        settles nodes in order of d_s(v) + d(v), the cost of the best s-t path through v: only
//        the corridor of nearly shortest paths, not the ball of radius D around t (which on road
//        graphs can hold most of the network). It runs until s is settled and grows on demand;
//        for a node it has not settled, its frontier key minus the potential bounds d(v);
//     2. Lawler's partition (1972): after accepting path Q that deviated from its parent at
//        position d, the unseen paths of Q's class are split by their first divergence from Q at a
//        position i > d and the arc a taken there. Each part is a *sidetrack* (Q, i, a) entered in
//        a heap with the lower bound cost(Q[0..i]) + w(a) + d(head(a)) (or its bound), in O(1);
//     3. a sidetrack is resolved only when its bound reaches the top (SB*'s laziness). If the tree
//        has not settled head(a), it first grows the tree until it has or until the bound passes
//        the next contender (then the sidetrack goes back in the heap). If the tree path from
//        head(a) avoids Q[0..i], the bound is exact and the path is assembled; otherwise an A*
//        search with the potential d() (the bound where not settled; consistent together) finds
//        the shortest continuation that avoids Q[0..i], giving up once it cannot beat the next
//        contender (the sidetrack goes back with the bound the search proved).
//   Complexity: one forward Dijkstra, plus the corridor the tree settles, plus O(len) heap entries
//   per accepted path, plus the resolving searches (bounded by the next contender).
#pragma once

#include <optional>
#include <span>
#include <type_traits>
#include <vector>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/ksp/detail/ksp_engine.hpp"
#include "dynroute/ksp/k_shortest_paths_types.hpp"
#include "dynroute/search/segment_graph.hpp"

namespace dynroute {

// A lazy enumeration over a KShortestPathsQuery; next() yields views valid until the query's
// next query. Made by KShortestPathsQuery::enumerate().
template <class Engine, class Dist, class W, class AF, class NF>
class PathEnumeration {
 public:
  PathEnumeration(Engine* engine, W w, AF arc_ok, NF node_ok, const void* context,
                  typename detail::PooledPaths<Dist>::TrimFn trim)
      : engine_(engine),
        w_(std::move(w)),
        arc_ok_(std::move(arc_ok)),
        node_ok_(std::move(node_ok)),
        context_(context),
        trim_(trim) {}

  std::optional<PathView<Dist>> next() {
    const auto p = engine_->next(detail::KspInputs<W, AF, NF>{w_, arc_ok_, node_ok_});
    if (!p) return std::nullopt;
    const PathView<Dist> v = engine_->pool().view(*p);
    return trim_ == nullptr ? v : trim_(context_, v);
  }
  const KShortestPathsStats& stats() const noexcept { return engine_->stats(); }

 private:
  Engine* engine_;
  W w_;
  AF arc_ok_;
  NF node_ok_;
  const void* context_;
  typename detail::PooledPaths<Dist>::TrimFn trim_;
};

template <BidirectionalDigraph G, class Dist = double>
class KShortestPathsQuery {
  using Segment = SegmentGraph<G, Dist>;
  using PlainEngine = detail::KspEngine<G, Dist>;
  using SegmentEngine = detail::KspEngine<Segment, Dist>;

 public:
  using distance_type = Dist;

  explicit KShortestPathsQuery(const G& g) : g_(&g), plain_(g, SameNode{}, g.num_nodes()) {}

  // The simple s-t paths in cost order, one per next().
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  auto enumerate(const W& w, NodeId s, NodeId t, AF arc_ok = {}, NF node_ok = {}) {
    plain_.reset(s, t);
    last_was_segment_ = false;
    return PathEnumeration<PlainEngine, Dist, detail::MetricRef<W>, AF, NF>(
        &plain_, detail::MetricRef<W>{&w}, std::move(arc_ok), std::move(node_ok), nullptr, nullptr);
  }

  // The simple paths from a source to a target, offsets counted, in cost order.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  auto enumerate(const W& w, std::span<const Endpoint<Dist>> sources,
                 std::span<const Endpoint<Dist>> targets, AF arc_ok = {}, NF node_ok = {}) {
    Segment& sg = segment_graph(sources, targets);
    segment_->reset(sg.super_source(), sg.super_target());
    last_was_segment_ = true;
    using SW = SegmentWeights<G, Dist, W>;
    using SA = SegmentArcFilter<G, Dist, AF>;
    using SN = SegmentNodeFilter<G, Dist, NF>;
    return PathEnumeration<SegmentEngine, Dist, SW, SA, SN>(
        &*segment_, SW{&sg, &w}, SA{&sg, std::move(arc_ok)}, SN{&sg, std::move(node_ok)}, &sg,
        &detail::trim_segment<Dist, Segment>);
  }

  // The first k simple s-t paths (fewer if the graph has fewer).
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  KShortestPathsView<Dist> run(const W& w, NodeId s, NodeId t, std::size_t k, const AF& arc_ok = {},
                               const NF& node_ok = {}) {
    check_k(k);
    if (k == 1) return single(forward().run(w, s, t, arc_ok, node_ok));
    plain_.reset(s, t);
    last_was_segment_ = false;
    return collect(plain_, detail::KspInputs<W, AF, NF>{w, arc_ok, node_ok}, k, nullptr, nullptr);
  }

  // The first k simple paths from a source to a target, offsets counted.
  template <ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  KShortestPathsView<Dist> run(const W& w, std::span<const Endpoint<Dist>> sources,
                               std::span<const Endpoint<Dist>> targets, std::size_t k,
                               const AF& arc_ok = {}, const NF& node_ok = {}) {
    check_k(k);
    if (k == 1) return single(forward().run(w, sources, targets, arc_ok, node_ok));
    Segment& sg = segment_graph(sources, targets);
    segment_->reset(sg.super_source(), sg.super_target());
    last_was_segment_ = true;
    const SegmentWeights<G, Dist, W> sw{&sg, &w};
    const SegmentArcFilter<G, Dist, const AF&> sa{&sg, arc_ok};
    const SegmentNodeFilter<G, Dist, const NF&> sn{&sg, node_ok};
    return collect(*segment_,
                   detail::KspInputs<decltype(sw), decltype(sa), decltype(sn)>{sw, sa, sn}, k, &sg,
                   &detail::trim_segment<Dist, Segment>);
  }

  // Counters of the last enumeration (k >= 2), single-pair or edge-to-segment.
  const KShortestPathsStats& stats() const noexcept {
    return last_was_segment_ ? segment_->stats() : plain_.stats();
  }

 private:
  static void check_k(std::size_t k) {
    if (k == 0) throw InvalidArgument("k_shortest_paths: k is 0; ask for at least one path");
  }
  Dijkstra<G, Dist>& forward() {
    if (!forward_) forward_.emplace(*g_);
    return *forward_;
  }
  Segment& segment_graph(std::span<const Endpoint<Dist>> sources,
                         std::span<const Endpoint<Dist>> targets) {
    if (!segment_graph_) {
      segment_graph_.emplace(*g_);
      segment_.emplace(*segment_graph_, SameNode{}, segment_graph_->num_nodes());
    }
    segment_graph_->assign(sources, targets);
    return *segment_graph_;
  }
  // The k == 1 answer: the forward search's path, if it found one.
  KShortestPathsView<Dist> single(bool found) {
    single_pool_.clear();
    ids_.clear();
    if (found) {
      forward_->path(single_path_);
      single_pool_.start(single_path_.nodes.front());
      for (std::size_t i = 0; i < single_path_.arcs.size(); ++i) {
        single_pool_.extend(single_path_.arcs[i], Dist(0), single_path_.nodes[i + 1]);
      }
      ids_.push_back(single_pool_.close(single_path_.cost, -1));
    }
    return KShortestPathsView<Dist>(
        detail::PooledPaths<Dist>(&single_pool_, ids_, nullptr, nullptr));
  }
  template <class Engine, class In>
  KShortestPathsView<Dist> collect(Engine& engine, const In& in, std::size_t k, const void* context,
                                   typename detail::PooledPaths<Dist>::TrimFn trim) {
    ids_.clear();
    while (ids_.size() < k) {
      const auto p = engine.next(in);
      if (!p) break;
      ids_.push_back(*p);
    }
    return KShortestPathsView<Dist>(detail::PooledPaths<Dist>(&engine.pool(), ids_, context, trim));
  }

  const G* g_;
  PlainEngine plain_;
  std::optional<Segment> segment_graph_;  // made on the first edge-to-segment query
  std::optional<SegmentEngine> segment_;
  std::optional<Dijkstra<G, Dist>> forward_;  // made on the first k == 1 query
  detail::PathPool<Dist> single_pool_;
  Path<Dist> single_path_;
  std::vector<std::uint32_t> ids_;
  bool last_was_segment_ = false;
};

// The first k simple s-t paths (fewer if the graph has fewer). Throws InvalidArgument for k == 0.
template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
KShortestPaths<distance_for_t<W>> k_shortest_paths(const G& g, const W& w, NodeId s, NodeId t,
                                                   std::size_t k, const AF& arc_ok = {},
                                                   const NF& node_ok = {}) {
  return KShortestPathsQuery<G, distance_for_t<W>>(g).run(w, s, t, k, arc_ok, node_ok).to_owned();
}

// An owning lazy generator: one query object and one enumeration (copies each path it yields).
// Keeps references to g and w: both must outlive it. The Key constructor judges simplicity on
// key(v) in [0, key_count) (used by the mandatory-arc search's layered graph): prefixes never
// repeat a key; a reported path may, and the caller drops it.
template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll,
          class Key = SameNode>
class KShortestPathsGenerator {
 public:
  using Dist = distance_for_t<W>;

  KShortestPathsGenerator(const G& g, const W& w, NodeId s, NodeId t, AF arc_ok = {},
                          NF node_ok = {})
      : KShortestPathsGenerator(g, w, s, t, std::move(arc_ok), std::move(node_ok), Key{},
                                g.num_nodes()) {}
  KShortestPathsGenerator(const G& g, const W& w, NodeId s, NodeId t, AF arc_ok, NF node_ok,
                          Key key, std::size_t key_count)
      : w_(&w),
        arc_ok_(std::move(arc_ok)),
        node_ok_(std::move(node_ok)),
        engine_(g, key, key_count) {
    engine_.reset(s, t);
  }

  // The next path in cost order, or nullopt when every simple s-t path has been reported.
  std::optional<Path<Dist>> next() {
    const auto p = engine_.next(detail::KspInputs<W, AF, NF>{*w_, arc_ok_, node_ok_});
    if (!p) return std::nullopt;
    return engine_.pool().view(*p).to_path();
  }
  const KShortestPathsStats& stats() const noexcept { return engine_.stats(); }

 private:
  const W* w_;
  AF arc_ok_;
  NF node_ok_;
  detail::KspEngine<G, Dist, Key> engine_;
};

}  // namespace dynroute
