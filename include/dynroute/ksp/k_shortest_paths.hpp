// Exact k shortest simple (loopless) s-t paths: Yen's problem, solved with a reverse shortest-path
// tree and lazily resolved sidetracks.
//
// Contract
//   KShortestPathsGenerator yields the simple s-t paths of a BidirectionalDigraph in non-decreasing
//   cost, one per next() call, until there are no more; k_shortest_paths() collects the first k.
//   A path is a sequence of arcs, so parallel arcs give distinct paths. Filters remove arcs and
//   nodes as in Dijkstra (the source is exempt from the node filter; a forbidden target means no
//   path). s == t yields the single path [s] of cost 0.
//   Order among equal costs (fixed for given graph, weights, s and t): a path is never reported
//   before the path it deviates from; among the paths ready at the same time the one with the
//   lexicographically smaller node sequence (then arc-id sequence) comes first.
//   Checked (InvalidArgument): ids in range; weights >= 0 and not NaN (every arc a search reads).
//   Method (our own implementation of published ideas):
//     1. a backward Dijkstra from t gives d(v) = dist(v, t) and a shortest tree path for every v
//        it settles (Martins & Pascoal 2003; the reverse SPT of SB/SB* by Kurz & Mutzel 2016). It
//        runs only until s is settled and resumes when a sidetrack needs a node beyond it (until
//        then the search radius bounds that node's distance), so local queries stay local;
//     2. Lawler's partition (1972): after accepting path Q that deviated from its parent at
//        position d, the unseen paths of Q's class are split by their first divergence from Q at a
//        position i > d and the arc a taken there. Each part is a *sidetrack* (Q, i, a) entered in
//        a heap with the lower bound cost(Q[0..i]) + w(a) + d(head(a)), in O(1), without a search;
//     3. a sidetrack is resolved only when its bound reaches the top (SB*'s laziness): if the tree
//        path from head(a) avoids Q[0..i], the bound is exact and the path is assembled; otherwise
//        an A* search with the exact potential d() finds the shortest continuation that avoids
//        Q[0..i], usually touching only a few nodes around the blocked prefix.
//   Complexity: at most one Dijkstra, plus O(len) heap entries per accepted path, plus the
//   resolutions;
//   scratch memory is allocated once per generator and reused by every resolution.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <vector>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/astar.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"
#include "dynroute/search/reverse_tree.hpp"

namespace dynroute {

// The distance type a metric's weights sum to: int64 for integer weights, double otherwise.
template <ArcWeights W>
using distance_for_t = std::conditional_t<std::is_integral_v<weight_t<W>>, std::int64_t, double>;

template <class Dist>
struct KShortestPaths {
  std::vector<Path<Dist>> paths;  // in non-decreasing cost
  std::vector<Dist> costs;        // costs[i] == paths[i].cost
};

// The identity on node ids: paths are simple in the graph itself.
struct SameNode {
  std::uint32_t operator()(NodeId v) const noexcept { return v.value(); }
};

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll,
          class Key = SameNode>
class KShortestPathsGenerator {
 public:
  using Dist = distance_for_t<W>;

  // Keeps references to g and w: both must outlive the generator.
  KShortestPathsGenerator(const G& g, const W& w, NodeId s, NodeId t, AF arc_ok = {},
                          NF node_ok = {})
      : KShortestPathsGenerator(g, w, s, t, std::move(arc_ok), std::move(node_ok), Key{},
                                g.num_nodes()) {}

  // Advanced: simplicity is judged on key(v) in [0, key_count) instead of v (used by the
  // mandatory-arc search, whose layered graph has several copies of each road node). Prefixes
  // never repeat a key; a reported path may, and the caller drops it.
  KShortestPathsGenerator(const G& g, const W& w, NodeId s, NodeId t, AF arc_ok, NF node_ok,
                          Key key, std::size_t key_count);

  // The next path in cost order, or nullopt when every simple s-t path has been reported.
  std::optional<Path<Dist>> next();

  // Counters for benchmarks and tuning.
  struct Stats {
    std::size_t sidetracks = 0;        // entered in the heap
    std::size_t resolved_by_tree = 0;  // exact without a search
    std::size_t resolved_by_search = 0;
    std::size_t search_nodes = 0;  // nodes labelled by the resolving searches
  };
  const Stats& stats() const noexcept { return stats_; }

 private:
  struct Accepted {
    Path<Dist> path;
    std::vector<Dist> prefix_cost;  // prefix_cost[i] = cost of the first i arcs
    std::int64_t deviation = -1;    // position of the spur node in the parent (-1 for the first)
  };
  struct Sidetrack {
    Dist bound;
    std::uint32_t path;
    std::uint32_t position;
    ArcId arc;
    bool tree_bound;  // bound uses d(head); otherwise the tree's radius (head not settled yet)
  };
  struct Ready {
    Path<Dist> path;
    std::int64_t deviation;
  };

  void accept(Path<Dist> p, std::int64_t deviation);
  void load_marks(std::uint32_t path_index);
  bool in_prefix(NodeId v, std::uint32_t position) const noexcept {
    const std::uint32_t k = key_(v);
    return mark_[k] == stamp_ && pos_[k] <= position;
  }
  std::optional<Path<Dist>> resolve(const Sidetrack& st);
  // The tree's node filter: the source is exempt, also when the tree reaches it from t's side.
  auto tree_filter() const {
    return [this](NodeId v) { return v == s_ || node_ok_(v); };
  }
  bool settle(NodeId v) { return tree_.settle(*w_, v, arc_ok_, tree_filter()); }
  static bool later_bound(const Sidetrack& a, const Sidetrack& b) noexcept;
  static bool later_ready(const Ready& a, const Ready& b) noexcept;

  const G* g_;
  const W* w_;
  NodeId s_, t_;
  AF arc_ok_;
  NF node_ok_;
  Key key_;
  std::uint32_t repeat_at_ =
      0;  // first position of the loaded path whose key repeats (or its size)
  bool started_ = false;
  bool finished_ = false;
  ReverseShortestPathTree<G, Dist> tree_;
  std::optional<AStar<G, Dist>> astar_;  // made on the first search: many queries need none
  std::vector<Accepted> accepted_;
  std::vector<Sidetrack> sidetracks_;  // a heap on `bound`
  std::vector<Ready> ready_;           // a heap on (cost, nodes, arcs)
  std::vector<std::uint32_t> mark_;    // == stamp_: the node is on the loaded path
  std::vector<std::uint32_t> pos_;     // its position there
  std::uint32_t stamp_ = 0;
  std::uint32_t loaded_ = ~std::uint32_t{0};
  Stats stats_;
};

// The first k simple s-t paths (fewer if the graph has fewer). Throws InvalidArgument for k == 0.
template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
KShortestPaths<distance_for_t<W>> k_shortest_paths(const G& g, const W& w, NodeId s, NodeId t,
                                                   std::size_t k, AF arc_ok = {}, NF node_ok = {});

// ---------------------------------------------------------------------------------------------
// Implementation

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
KShortestPathsGenerator<G, W, AF, NF, Key>::KShortestPathsGenerator(const G& g, const W& w,
                                                                    NodeId s, NodeId t, AF arc_ok,
                                                                    NF node_ok, Key key,
                                                                    std::size_t key_count)
    : g_(&g),
      w_(&w),
      s_(s),
      t_(t),
      arc_ok_(std::move(arc_ok)),
      node_ok_(std::move(node_ok)),
      key_(std::move(key)),
      tree_(g),
      mark_(key_count, 0),
      pos_(key_count, 0) {
  detail::check_node(s, g.num_nodes(), "source");
  detail::check_node(t, g.num_nodes(), "target");
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
bool KShortestPathsGenerator<G, W, AF, NF, Key>::later_bound(const Sidetrack& a,
                                                             const Sidetrack& b) noexcept {
  if (a.bound != b.bound) return a.bound > b.bound;
  if (a.path != b.path) return a.path > b.path;
  if (a.position != b.position) return a.position > b.position;
  return a.arc > b.arc;
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
bool KShortestPathsGenerator<G, W, AF, NF, Key>::later_ready(const Ready& a,
                                                             const Ready& b) noexcept {
  if (a.path.cost != b.path.cost) return a.path.cost > b.path.cost;
  if (a.path.nodes != b.path.nodes) return b.path.nodes < a.path.nodes;
  return b.path.arcs < a.path.arcs;
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
void KShortestPathsGenerator<G, W, AF, NF, Key>::load_marks(std::uint32_t path_index) {
  if (loaded_ == path_index) return;
  if (++stamp_ == 0) {  // wrapped: clear and start again
    std::fill(mark_.begin(), mark_.end(), 0);
    stamp_ = 1;
  }
  const auto& nodes = accepted_[path_index].path.nodes;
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
  loaded_ = path_index;
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
void KShortestPathsGenerator<G, W, AF, NF, Key>::accept(Path<Dist> p, std::int64_t deviation) {
  Accepted acc;
  acc.prefix_cost.resize(p.arcs.size() + 1);
  acc.prefix_cost[0] = Dist(0);
  for (std::size_t i = 0; i < p.arcs.size(); ++i) {
    acc.prefix_cost[i + 1] = acc.prefix_cost[i] + static_cast<Dist>((*w_)(p.arcs[i]));
  }
  acc.path = std::move(p);
  acc.deviation = deviation;
  accepted_.push_back(std::move(acc));
  const auto index = static_cast<std::uint32_t>(accepted_.size() - 1);
  load_marks(index);
  const Accepted& q = accepted_.back();
  // Sidetracks at every position after the deviation, up to the node before t (or before the
  // first repeated key: every path through that prefix would repeat it too).
  for (std::size_t i = static_cast<std::size_t>(deviation + 1);
       i + 1 < q.path.nodes.size() && i < repeat_at_; ++i) {
    const NodeId u = q.path.nodes[i];
    for (ArcId a : g_->out_arcs(u)) {
      if (a == q.path.arcs[i] || !arc_ok_(a)) continue;
      const NodeId v = g_->head(a);
      if (in_prefix(v, static_cast<std::uint32_t>(i)) || !node_ok_(v)) continue;
      // The tree grows on demand: an unsettled head is bounded by the tree's radius for now.
      const bool known = tree_.settled(v);
      if (!known && tree_.complete()) continue;  // v cannot reach t
      const auto wa = (*w_)(a);
      detail::check_weight(a, wa);
      const Dist rest = known ? tree_.distance_to_target(v) : tree_.radius();
      sidetracks_.push_back({q.prefix_cost[i] + static_cast<Dist>(wa) + rest, index,
                             static_cast<std::uint32_t>(i), a, known});
      std::push_heap(sidetracks_.begin(), sidetracks_.end(), later_bound);
      ++stats_.sidetracks;
    }
  }
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
std::optional<Path<typename KShortestPathsGenerator<G, W, AF, NF, Key>::Dist>>
KShortestPathsGenerator<G, W, AF, NF, Key>::resolve(const Sidetrack& st) {
  load_marks(st.path);
  const Accepted& q = accepted_[st.path];
  const NodeId v = g_->head(st.arc);
  // 1. The tree path from v, if it avoids the prefix.
  bool simple = true;
  for (NodeId x = v; x != t_; x = g_->head(tree_.next_arc(x))) {
    if (in_prefix(x, st.position)) {
      simple = false;
      break;
    }
  }
  Path<Dist> tail;
  if (simple) {
    ++stats_.resolved_by_tree;
    tail = tree_.path_from(v);
  } else {
    // 2. A* from v with the exact potential, never entering the prefix.
    ++stats_.resolved_by_search;
    // Potential: d(x) where settled, else the radius (a lower bound there). Both are consistent
    // together: a settled node's d is at most the radius, an unsettled one's at least.
    const bool complete = tree_.complete();
    const Dist radius = tree_.radius();
    auto node_ok = [&](NodeId x) {
      return !in_prefix(x, st.position) && (tree_.settled(x) || !complete) && node_ok_(x);
    };
    auto potential = [&](NodeId x) {
      return tree_.settled(x) ? tree_.distance_to_target(x) : radius;
    };
    if (!astar_) astar_.emplace(*g_);
    auto found = astar_->shortest_path(*w_, potential, v, t_, arc_ok_, node_ok);
    stats_.search_nodes += astar_->touched_count();
    if (!found) return std::nullopt;
    tail = std::move(*found);
  }
  Path<Dist> p;
  p.nodes.assign(q.path.nodes.begin(), q.path.nodes.begin() + st.position + 1);
  p.arcs.assign(q.path.arcs.begin(), q.path.arcs.begin() + st.position);
  p.arcs.push_back(st.arc);
  p.nodes.insert(p.nodes.end(), tail.nodes.begin(), tail.nodes.end());
  p.arcs.insert(p.arcs.end(), tail.arcs.begin(), tail.arcs.end());
  p.cost = q.prefix_cost[st.position] + static_cast<Dist>((*w_)(st.arc)) + tail.cost;
  return p;
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF, class Key>
std::optional<Path<typename KShortestPathsGenerator<G, W, AF, NF, Key>::Dist>>
KShortestPathsGenerator<G, W, AF, NF, Key>::next() {
  if (finished_) return std::nullopt;
  if (!started_) {
    started_ = true;
    if (s_ == t_) {
      finished_ = true;
      return Path<Dist>{{s_}, {}, Dist(0)};
    }
    // The reverse tree grows only until s is settled; sidetracks grow it further on demand.
    tree_.start(*w_, t_, arc_ok_, tree_filter());
    if (!node_ok_(t_) || !settle(s_)) {
      finished_ = true;
      return std::nullopt;
    }
    Path<Dist> first = tree_.path_from(s_);
    accept(first, -1);
    return first;
  }
  for (;;) {
    // Resolve every sidetrack whose bound does not exceed the best ready path: after that no
    // unresolved part can hold a cheaper path.
    while (!sidetracks_.empty() &&
           (ready_.empty() || !(ready_.front().path.cost < sidetracks_.front().bound))) {
      std::pop_heap(sidetracks_.begin(), sidetracks_.end(), later_bound);
      Sidetrack st = sidetracks_.back();
      sidetracks_.pop_back();
      if (!st.tree_bound) {
        // Grow the tree to the head, then bound it properly; back to the heap if that is larger.
        const NodeId v = g_->head(st.arc);
        if (!settle(v)) continue;  // v cannot reach t
        const Dist exact = accepted_[st.path].prefix_cost[st.position] +
                           static_cast<Dist>((*w_)(st.arc)) + tree_.distance_to_target(v);
        st.tree_bound = true;
        if (st.bound < exact) {
          st.bound = exact;
          sidetracks_.push_back(st);
          std::push_heap(sidetracks_.begin(), sidetracks_.end(), later_bound);
          continue;
        }
      }
      if (auto p = resolve(st)) {
        ready_.push_back({std::move(*p), static_cast<std::int64_t>(st.position)});
        std::push_heap(ready_.begin(), ready_.end(), later_ready);
      }
    }
    if (ready_.empty()) {
      finished_ = true;
      return std::nullopt;
    }
    std::pop_heap(ready_.begin(), ready_.end(), later_ready);
    Ready best = std::move(ready_.back());
    ready_.pop_back();
    Path<Dist> out = best.path;
    accept(std::move(best.path), best.deviation);
    return out;
  }
}

template <BidirectionalDigraph G, ArcWeights W, ArcFilter AF, NodeFilter NF>
KShortestPaths<distance_for_t<W>> k_shortest_paths(const G& g, const W& w, NodeId s, NodeId t,
                                                   std::size_t k, AF arc_ok, NF node_ok) {
  if (k == 0) throw InvalidArgument("k_shortest_paths: k is 0; ask for at least one path");
  KShortestPathsGenerator<G, W, AF, NF> gen(g, w, s, t, std::move(arc_ok), std::move(node_ok));
  KShortestPaths<distance_for_t<W>> out;
  while (out.paths.size() < k) {
    auto p = gen.next();
    if (!p) break;
    out.costs.push_back(p->cost);
    out.paths.push_back(std::move(*p));
  }
  return out;
}

}  // namespace dynroute
