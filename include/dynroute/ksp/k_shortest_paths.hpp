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
//     1. a backward Dijkstra from t gives d(v) = dist(v, t) and a shortest tree path for every v
//        it settles (Martins & Pascoal 2003; the reverse SPT of SB/SB* by Kurz & Mutzel 2016). It
//        runs only until s is settled, so local queries stay local: beyond it the search radius
//        bounds every node's distance (growing the tree on demand instead settled 30 % more nodes
//        on Ingolstadt21 and was slower; it made no difference on NY or the 300 x 300 grid);
//     2. Lawler's partition (1972): after accepting path Q that deviated from its parent at
//        position d, the unseen paths of Q's class are split by their first divergence from Q at a
//        position i > d and the arc a taken there. Each part is a *sidetrack* (Q, i, a) entered in
//        a heap with the lower bound cost(Q[0..i]) + w(a) + d(head(a)), in O(1), without a search;
//     3. a sidetrack is resolved only when its bound reaches the top (SB*'s laziness): if the tree
//        path from head(a) avoids Q[0..i], the bound is exact and the path is assembled; otherwise
//        (and if head(a) lies beyond the tree) an A* search with the potential d() inside the tree
//        and the radius outside (consistent together) finds the shortest continuation that
//        avoids Q[0..i], usually touching only a few nodes around the blocked prefix.
//   Complexity: at most one Dijkstra, plus O(len) heap entries per accepted path, plus the
//   resolutions.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>
#include <vector>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/ksp/detail/path_pool.hpp"
#include "dynroute/search/astar.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/search/path.hpp"
#include "dynroute/search/reverse_tree.hpp"
#include "dynroute/search/segment_graph.hpp"

namespace dynroute {

template <class Dist>
struct KShortestPaths {
  std::vector<Path<Dist>> paths;  // in non-decreasing cost
  std::vector<Dist> costs;        // costs[i] == paths[i].cost
  friend bool operator==(const KShortestPaths&, const KShortestPaths&) = default;
};

// The paths of one query, as views into the query object (valid until its next query).
template <class Dist>
class KShortestPathsView {
 public:
  KShortestPathsView() = default;
  explicit KShortestPathsView(detail::PooledPaths<Dist> paths) : paths_(paths) {}
  std::size_t size() const noexcept { return paths_.size(); }
  bool empty() const noexcept { return paths_.empty(); }
  PathView<Dist> operator[](std::size_t i) const { return paths_[i]; }
  Dist cost(std::size_t i) const noexcept { return paths_.cost(i); }
  KShortestPaths<Dist> to_owned() const {
    KShortestPaths<Dist> out;
    for (std::size_t i = 0; i < size(); ++i) {
      out.paths.push_back((*this)[i].to_path());
      out.costs.push_back(cost(i));
    }
    return out;
  }

 private:
  detail::PooledPaths<Dist> paths_;
};

// The identity on node ids: paths are simple in the graph itself.
struct SameNode {
  std::uint32_t operator()(NodeId v) const noexcept { return v.value(); }
};

// Counters for benchmarks and tuning.
struct KShortestPathsStats {
  std::size_t sidetracks = 0;        // entered in the heap
  std::size_t resolved_by_tree = 0;  // exact without a search
  std::size_t resolved_by_search = 0;
  std::size_t search_nodes = 0;  // nodes labelled by the resolving searches
  std::size_t tree_nodes = 0;    // nodes the reverse tree settled
};

namespace detail {

// The metric, filters and ends of one enumeration.
template <class W, class AF, class NF>
struct KspInputs {
  const W& w;
  const AF& arc_ok;
  const NF& node_ok;
};

// The algorithm of the contract on one graph type, with its scratch. Simplicity is judged on
// key(v) in [0, key_count) (the identity, or the road node of a layered graph's node).
template <BidirectionalDigraph G, class Dist, class Key = SameNode>
class KspEngine {
 public:
  using Index = std::uint32_t;

  KspEngine(const G& g, Key key, std::size_t key_count)
      : g_(&g), key_(std::move(key)), tree_(g), mark_(key_count, 0), pos_(key_count, 0) {}

  // Begins a new enumeration from s to t; O(what the previous one touched).
  void reset(NodeId s, NodeId t) {
    check_node(s, g_->num_nodes(), "source");
    check_node(t, g_->num_nodes(), "target");
    s_ = s;
    t_ = t;
    started_ = finished_ = false;
    pool_.clear();
    sidetracks_.clear();
    ready_.clear();
    loaded_ = none;
    stats_ = {};
  }

  // The next path in cost order (an index into pool()), or nullopt when there is none left.
  // Pass the same metric and filters to every call of one enumeration.
  template <class W, class AF, class NF>
  std::optional<Index> next(const KspInputs<W, AF, NF>& in);

  const PathPool<Dist>& pool() const noexcept { return pool_; }
  const KShortestPathsStats& stats() const noexcept {
    stats_.tree_nodes = tree_.settled_count();
    return stats_;
  }

 private:
  static constexpr Index none = ~Index{0};
  struct Sidetrack {
    Dist bound;
    Index path;  // in the pool
    std::uint32_t position;
    ArcId arc;
  };

  template <class W, class AF, class NF>
  std::optional<Index> first(const KspInputs<W, AF, NF>& in);
  template <class W, class AF, class NF>
  void accept(const KspInputs<W, AF, NF>& in, Index p);
  template <class W, class AF, class NF>
  std::optional<Index> resolve(const KspInputs<W, AF, NF>& in, const Sidetrack& st);
  // The tree's node filter: the source is exempt, also when the tree reaches it from t's side.
  template <class NF>
  auto tree_filter(const NF& node_ok) const {
    return [this, &node_ok](NodeId v) { return v == s_ || node_ok(v); };
  }
  template <class W>
  void append_tree_path(const W& w, NodeId v) {
    for (ArcId a = tree_.next_arc(v); a.valid(); a = tree_.next_arc(g_->head(a))) {
      pool_.extend(a, static_cast<Dist>(w(a)), g_->head(a));
    }
  }
  void load_marks(Index p);
  bool in_prefix(NodeId v, std::uint32_t position) const noexcept {
    const std::uint32_t k = key_(v);
    return mark_[k] == stamp_ && pos_[k] <= position;
  }
  void push_sidetrack(const Sidetrack& st) {
    sidetracks_.push_back(st);
    std::push_heap(sidetracks_.begin(), sidetracks_.end(), later_bound);
  }
  static bool later_bound(const Sidetrack& a, const Sidetrack& b) noexcept;
  bool later_ready(Index a, Index b) const noexcept;

  const G* g_;
  Key key_;
  NodeId s_, t_;
  bool started_ = false;
  bool finished_ = false;
  ReverseShortestPathTree<G, Dist> tree_;
  std::optional<AStar<G, Dist>> astar_;  // made on the first search: many queries need none
  Path<Dist> tail_;                      // the A* continuation, its memory reused
  PathPool<Dist> pool_;
  std::vector<Sidetrack> sidetracks_;  // a heap on `bound`
  std::vector<Index> ready_;           // a heap on (cost, nodes, arcs)
  std::vector<std::uint32_t> mark_;    // == stamp_: the key is on the loaded path
  std::vector<std::uint32_t> pos_;     // its position there
  std::uint32_t stamp_ = 0;
  std::uint32_t repeat_at_ = 0;  // first position of the loaded path whose key repeats (or size)
  Index loaded_ = none;
  mutable KShortestPathsStats stats_;
};

template <class Dist, class G>
PathView<Dist> trim_segment(const void* graph, PathView<Dist> p) {
  return static_cast<const G*>(graph)->trim(p);
}

// Holds a metric by reference and forwards to it (so enumerations store metrics by value).
template <ArcWeights W>
struct MetricRef {
  const W* w;
  decltype(auto) operator()(ArcId a) const { return (*w)(a); }
};

}  // namespace detail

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

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

template <BidirectionalDigraph G, class Dist, class Key>
bool KspEngine<G, Dist, Key>::later_bound(const Sidetrack& a, const Sidetrack& b) noexcept {
  if (a.bound != b.bound) return a.bound > b.bound;
  if (a.path != b.path) return a.path > b.path;
  if (a.position != b.position) return a.position > b.position;
  return a.arc > b.arc;
}

template <BidirectionalDigraph G, class Dist, class Key>
bool KspEngine<G, Dist, Key>::later_ready(Index a, Index b) const noexcept {
  if (pool_.cost(a) != pool_.cost(b)) return pool_.cost(a) > pool_.cost(b);
  const auto an = pool_.nodes(a), bn = pool_.nodes(b);
  if (!std::equal(an.begin(), an.end(), bn.begin(), bn.end())) {
    return std::lexicographical_compare(bn.begin(), bn.end(), an.begin(), an.end());
  }
  const auto aa = pool_.arcs(a), ba = pool_.arcs(b);
  return std::lexicographical_compare(ba.begin(), ba.end(), aa.begin(), aa.end());
}

template <BidirectionalDigraph G, class Dist, class Key>
void KspEngine<G, Dist, Key>::load_marks(Index p) {
  if (loaded_ == p) return;
  if (++stamp_ == 0) {  // wrapped: clear and start again
    std::fill(mark_.begin(), mark_.end(), 0);
    stamp_ = 1;
  }
  const auto nodes = pool_.nodes(p);
  repeat_at_ = static_cast<std::uint32_t>(nodes.size());
  for (std::uint32_t i = 0; i < nodes.size(); ++i) {
    const std::uint32_t k = key_(nodes[i]);
    if (mark_[k] == stamp_) {  // a repeated key: keep its first position
      repeat_at_ = std::min(repeat_at_, i);
      continue;
    }
    mark_[k] = stamp_;
    pos_[k] = i;
  }
  loaded_ = p;
}

template <BidirectionalDigraph G, class Dist, class Key>
template <class W, class AF, class NF>
void KspEngine<G, Dist, Key>::accept(const KspInputs<W, AF, NF>& in, Index p) {
  load_marks(p);
  const auto nodes = pool_.nodes(p);
  const auto arcs = pool_.arcs(p);
  // Sidetracks at every position after the deviation, up to the node before t (or before the
  // first repeated key: every path through that prefix would repeat it too).
  for (std::size_t i = static_cast<std::size_t>(pool_.deviation(p) + 1);
       i + 1 < nodes.size() && i < repeat_at_; ++i) {
    for (ArcId a : g_->out_arcs(nodes[i])) {
      if (a == arcs[i] || !in.arc_ok(a)) continue;
      const NodeId v = g_->head(a);
      if (in_prefix(v, static_cast<std::uint32_t>(i)) || !in.node_ok(v)) continue;
      // A head outside the tree is bounded by the tree's radius.
      const bool known = tree_.settled(v);
      if (!known && tree_.complete()) continue;  // v cannot reach t
      const auto wa = in.w(a);
      check_weight(a, wa);
      const Dist rest = known ? tree_.distance_to_target(v) : tree_.radius();
      push_sidetrack(
          {pool_.prefix(p, i) + static_cast<Dist>(wa) + rest, p, static_cast<std::uint32_t>(i), a});
      ++stats_.sidetracks;
    }
  }
}

template <BidirectionalDigraph G, class Dist, class Key>
template <class W, class AF, class NF>
std::optional<typename KspEngine<G, Dist, Key>::Index> KspEngine<G, Dist, Key>::resolve(
    const KspInputs<W, AF, NF>& in, const Sidetrack& st) {
  load_marks(st.path);
  const NodeId v = g_->head(st.arc);
  const Dist head_cost = pool_.prefix(st.path, st.position) + static_cast<Dist>(in.w(st.arc));
  // 1. The tree path from v, if v is in the tree and its path avoids the prefix.
  bool simple = tree_.settled(v);
  for (NodeId x = v; simple && x != t_; x = g_->head(tree_.next_arc(x))) {
    if (in_prefix(x, st.position)) {
      simple = false;
      break;
    }
  }
  if (simple) {
    ++stats_.resolved_by_tree;
    pool_.start_with_prefix(st.path, st.position + 1);
    pool_.extend(st.arc, static_cast<Dist>(in.w(st.arc)), v);
    append_tree_path(in.w, v);
    return pool_.close(head_cost + tree_.distance_to_target(v), st.position);
  }
  // 2. A* from v with the exact potential, never entering the prefix.
  ++stats_.resolved_by_search;
  // Potential: d(x) where settled, else the radius (a lower bound there). Both are consistent
  // together: a settled node's d is at most the radius, an unsettled one's at least.
  const bool complete = tree_.complete();
  const Dist radius = tree_.radius();
  auto node_ok = [&](NodeId x) {
    return !in_prefix(x, st.position) && (tree_.settled(x) || !complete) && in.node_ok(x);
  };
  auto potential = [&](NodeId x) {
    return tree_.settled(x) ? tree_.distance_to_target(x) : radius;
  };
  if (!astar_) astar_.emplace(*g_);
  const bool found = astar_->run(in.w, potential, v, t_, in.arc_ok, node_ok);
  stats_.search_nodes += astar_->touched_count();
  if (!found) return std::nullopt;
  astar_->path(tail_);
  pool_.start_with_prefix(st.path, st.position + 1);
  pool_.extend(st.arc, static_cast<Dist>(in.w(st.arc)), v);
  for (std::size_t i = 0; i < tail_.arcs.size(); ++i) {
    pool_.extend(tail_.arcs[i], static_cast<Dist>(in.w(tail_.arcs[i])), tail_.nodes[i + 1]);
  }
  return pool_.close(head_cost + tail_.cost, st.position);
}

template <BidirectionalDigraph G, class Dist, class Key>
template <class W, class AF, class NF>
std::optional<typename KspEngine<G, Dist, Key>::Index> KspEngine<G, Dist, Key>::first(
    const KspInputs<W, AF, NF>& in) {
  if (s_ == t_) {
    finished_ = true;
    pool_.start(s_);
    return pool_.close(Dist(0), -1);
  }
  // The reverse tree grows only until s is settled; sidetracks grow it further on demand.
  tree_.start(in.w, t_, in.arc_ok, tree_filter(in.node_ok));
  if (!in.node_ok(t_) || !tree_.settle(in.w, s_, in.arc_ok, tree_filter(in.node_ok))) {
    finished_ = true;
    return std::nullopt;
  }
  pool_.start(s_);
  append_tree_path(in.w, s_);
  const Index p = pool_.close(tree_.distance_to_target(s_), -1);
  accept(in, p);
  return p;
}

template <BidirectionalDigraph G, class Dist, class Key>
template <class W, class AF, class NF>
std::optional<typename KspEngine<G, Dist, Key>::Index> KspEngine<G, Dist, Key>::next(
    const KspInputs<W, AF, NF>& in) {
  if (finished_) return std::nullopt;
  if (!started_) {
    started_ = true;
    return first(in);
  }
  auto ready_later = [this](Index a, Index b) { return later_ready(a, b); };
  // Resolve every sidetrack whose bound does not exceed the best ready path: after that no
  // unresolved part can hold a cheaper path.
  while (!sidetracks_.empty() &&
         (ready_.empty() || !(pool_.cost(ready_.front()) < sidetracks_.front().bound))) {
    std::pop_heap(sidetracks_.begin(), sidetracks_.end(), later_bound);
    const Sidetrack st = sidetracks_.back();
    sidetracks_.pop_back();
    if (const auto p = resolve(in, st)) {
      ready_.push_back(*p);
      std::push_heap(ready_.begin(), ready_.end(), ready_later);
    }
  }
  if (ready_.empty()) {
    finished_ = true;
    return std::nullopt;
  }
  std::pop_heap(ready_.begin(), ready_.end(), ready_later);
  const Index best = ready_.back();
  ready_.pop_back();
  accept(in, best);
  return best;
}

}  // namespace detail

}  // namespace dynroute
