// KspEngine: the exact k-shortest-simple-paths search on one graph type (the graph, or its
// SegmentGraph), with its scratch; KShortestPathsQuery (ksp/k_shortest_paths.hpp) holds one per
// graph type and states its contract.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>
#include <vector>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/ksp/detail/path_pool.hpp"
#include "dynroute/ksp/k_shortest_paths_types.hpp"
#include "dynroute/search/astar.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/search/path.hpp"
#include "dynroute/search/reverse_tree.hpp"
#include "dynroute/search/segment_graph.hpp"

namespace dynroute::detail {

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
      : g_(&g),
        key_(std::move(key)),
        forward_(g),
        tree_(g),
        mark_(key_count, 0),
        pos_(key_count, 0) {}

  // Begins a new enumeration from s to t; O(what the previous one touched).
  void reset(NodeId s, NodeId t) {
    check_node(s, g_->num_nodes(), "source");
    check_node(t, g_->num_nodes(), "target");
    s_ = s;
    t_ = t;
    started_ = finished_ = tree_started_ = false;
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
    stats_.tree_nodes = tree_started_ ? tree_.settled_count() : 0;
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
  // The best path of a sidetrack's part (none: it has none), or `deferred` when every path of
  // the part costs more than `rival`: then st.bound is raised above the rival.
  static constexpr Index deferred = none - 1;
  template <class W, class AF, class NF>
  Index resolve(const KspInputs<W, AF, NF>& in, Sidetrack& st, Dist rival);
  template <class W, class AF, class NF>
  bool tighten(const KspInputs<W, AF, NF>& in, Sidetrack& st, Dist rival);
  // The tree's potential: the forward distance from s, capped at d(s, t) (the minimum of two
  // consistent potentials is consistent). It steers the tree along the s-t corridor.
  auto forward_potential() const {
    return [this](NodeId v) {
      const Dist d = forward_.distance(v);
      return d < forward_cost_ ? d : forward_cost_;
    };
  }
  // How far the tree grows when a sidetrack needs its frontier at `needed`: to D plus
  // tree_growth times the detour needed - D, so that a sidetrack rarely goes back in the heap more
  // than once. Factors 1, 2, 4, 9, 17 and 65 were measured on grid_50, Ingolstadt21, Bad
  // Hersfeld and the DIMACS graphs: 9 halves the requeues of 1 and keeps the tree small.
  static constexpr Dist tree_growth = 9;
  Dist growth_limit(Dist needed) const noexcept {
    if (needed == infinity<Dist>() || !(needed > forward_cost_)) return needed;
    const Dist excess = needed - forward_cost_;
    const Dist room = infinity<Dist>() - needed;  // integer metrics: no overflow
    return excess < room / tree_growth ? forward_cost_ + tree_growth * excess : needed;
  }
  // A lower bound on dist(v, t): exact where the tree is settled, else what the guided tree's
  // frontier implies (infinity once the tree is complete: v cannot reach t).
  Dist distance_bound(NodeId v) const noexcept {
    if (tree_.settled(v)) return tree_.distance_to_target(v);
    if (tree_.complete()) return infinity<Dist>();
    const Dist frontier = tree_.radius(), p = forward_potential()(v);
    return frontier > p ? frontier - p : Dist(0);
  }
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
    std::push_heap(sidetracks_.begin(), sidetracks_.end(), by_later_bound);
  }
  static bool later_bound(const Sidetrack& a, const Sidetrack& b) noexcept;
  // later_bound as an object, so that the heap algorithms inline it.
  static constexpr auto by_later_bound = [](const Sidetrack& a, const Sidetrack& b) noexcept {
    return later_bound(a, b);
  };
  bool later_ready(Index a, Index b) const noexcept;

  const G* g_;
  Key key_;
  NodeId s_, t_;
  bool started_ = false;
  bool tree_started_ = false;  // this enumeration's tree (stats() reads its count)
  bool finished_ = false;
  Dijkstra<G, Dist> forward_;  // s to t first: its distances guide the tree
  Dist forward_cost_{};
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

// ---------------------------------------------------------------------------------------------
// Implementation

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
      // A head outside the tree is bounded by the tree's frontier.
      const Dist rest = distance_bound(v);
      if (rest == infinity<Dist>()) continue;  // v cannot reach t
      const auto wa = in.w(a);
      check_weight(a, wa);
      push_sidetrack(
          {pool_.prefix(p, i) + static_cast<Dist>(wa) + rest, p, static_cast<std::uint32_t>(i), a});
      ++stats_.sidetracks;
    }
  }
}

template <BidirectionalDigraph G, class Dist, class Key>
template <class W, class AF, class NF>
typename KspEngine<G, Dist, Key>::Index KspEngine<G, Dist, Key>::resolve(
    const KspInputs<W, AF, NF>& in, Sidetrack& st, Dist rival) {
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
  // 2. A* from v, never entering the prefix, given up once it cannot beat the rival.
  ++stats_.resolved_by_search;
  // Potential: distance_bound(), consistent: d(x) where settled, and where not the frontier
  // minus the forward potential, which is consistent itself and at most d(x) on settled nodes.
  const bool complete = tree_.complete();
  auto node_ok = [&](NodeId x) {
    return !in_prefix(x, st.position) && (tree_.settled(x) || !complete) && in.node_ok(x);
  };
  auto potential = [&](NodeId x) { return distance_bound(x); };
  if (!astar_) astar_.emplace(*g_);
  const Dist limit = rival == infinity<Dist>() ? rival : rival - std::min(rival, head_cost);
  bool found = astar_->run(in.w, potential, v, t_, in.arc_ok, node_ok, limit);
  stats_.search_nodes += astar_->touched_count();
  if (!found && astar_->stopped_at() != infinity<Dist>()) {
    st.bound = head_cost + astar_->stopped_at();
    if (rival < st.bound) return deferred;
    // Rounding made the raised bound no higher than the rival: search to the end instead.
    found = astar_->run(in.w, potential, v, t_, in.arc_ok, node_ok);
    stats_.search_nodes += astar_->touched_count();
  }
  if (!found) return none;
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
bool KspEngine<G, Dist, Key>::tighten(const KspInputs<W, AF, NF>& in, Sidetrack& st, Dist rival) {
  const NodeId v = g_->head(st.arc);
  const Dist head_cost = pool_.prefix(st.path, st.position) + static_cast<Dist>(in.w(st.arc));
  if (!tree_.settled(v)) {
    // The bound head_cost + frontier - p(v) passes the rival once the frontier passes `needed`.
    const auto potential = forward_potential();
    const Dist needed =
        rival == infinity<Dist>() ? rival : rival - std::min(rival, head_cost) + potential(v);
    tree_.settle(in.w, v, in.arc_ok, tree_filter(in.node_ok), potential, growth_limit(needed));
    if (!tree_.settled(v) && tree_.complete()) return false;  // v cannot reach t
  }
  st.bound = head_cost + distance_bound(v);
  return true;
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
  // One forward search from s to t, then the reverse tree guided by its distances: it grows
  // only along the s-t corridor until s is settled, and sidetracks grow it further on demand.
  if (!in.node_ok(t_)) {
    finished_ = true;
    return std::nullopt;
  }
  const bool reached = forward_.run(in.w, s_, t_, in.arc_ok, in.node_ok);
  stats_.forward_nodes = forward_.touched_nodes().size();
  if (!reached) {
    finished_ = true;
    return std::nullopt;
  }
  forward_cost_ = forward_.target_cost();
  const auto potential = forward_potential();
  tree_.start(in.w, t_, in.arc_ok, tree_filter(in.node_ok), potential);
  tree_started_ = true;
  if (!tree_.settle(in.w, s_, in.arc_ok, tree_filter(in.node_ok), potential)) {
    finished_ = true;  // (the first search found a path, so the tree reaches s: defensive)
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
    std::pop_heap(sidetracks_.begin(), sidetracks_.end(), by_later_bound);
    Sidetrack st = sidetracks_.back();
    sidetracks_.pop_back();
    const Dist rival = std::min(sidetracks_.empty() ? infinity<Dist>() : sidetracks_.front().bound,
                                ready_.empty() ? infinity<Dist>() : pool_.cost(ready_.front()));
    if (!tighten(in, st, rival)) continue;
    if (rival < st.bound) {  // no longer the best: back in the heap with its tighter bound
      ++stats_.requeued;
      push_sidetrack(st);
      continue;
    }
    const Index p = resolve(in, st, rival);
    if (p == deferred) {
      ++stats_.requeued;
      push_sidetrack(st);
    } else if (p != none) {
      ready_.push_back(p);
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

}  // namespace dynroute::detail
