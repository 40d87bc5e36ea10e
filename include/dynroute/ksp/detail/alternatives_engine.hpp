// AlternativesEngine: the three alternatives methods (exact filter, ESX, penalty) on one graph
// type, with their scratch; AlternativesQuery (ksp/alternatives.hpp) holds one per graph type
// and states their contract.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "dynroute/ksp/alternatives_types.hpp"
#include "dynroute/ksp/detail/kept_paths.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/astar.hpp"
#include "dynroute/search/detail/reach_check.hpp"
#include "dynroute/search/reverse_tree.hpp"

namespace dynroute::detail {

template <class W, class L, class AF, class NF>
struct AlternativesInputs {
  const W& w;
  const L& length;
  const AF& arc_ok;
  const NF& node_ok;
};

// The three methods on one graph type (g, or its SegmentGraph), with their scratch.
template <BidirectionalDigraph G, class Dist>
class AlternativesEngine {
 public:
  explicit AlternativesEngine(const G& g) : g_(&g), tree_(g), state_(g.num_arcs(), usable) {}

  template <class In>
  const KeptPaths<Dist>& run(const In& in, NodeId s, NodeId t, const AlternativesOptions& o);
  std::size_t searches() const noexcept { return searches_; }
  bool budget_exhausted() const noexcept { return budget_exhausted_; }
  // Nodes the last run's searches touched: the reverse tree's settled nodes plus the nodes every
  // A* search labelled (exact filter: its k-shortest-paths engine's counts).
  std::size_t nodes_touched() const noexcept { return nodes_touched_; }
  // The reverse tree the last run grew from t (ESX and penalty), or nullptr.
  const ReverseShortestPathTree<G, Dist>* tree() const noexcept {
    return tree_grown_ ? &tree_ : nullptr;
  }

 private:
  enum ArcState : std::uint8_t { usable, excluded, kept_for_good };

  template <class In>
  void exact_filter(const In& in, NodeId s, NodeId t, const AlternativesOptions& o);
  template <class In>
  void esx(const In& in, NodeId s, NodeId t, const AlternativesOptions& o);
  template <class In>
  void penalty(const In& in, NodeId s, NodeId t, const AlternativesOptions& o);
  // Grows the reverse tree from t until s is settled and offers its path; false if unreachable.
  template <class In>
  bool offer_tree_path(const In& in, NodeId s, NodeId t);
  template <class In>
  auto tree_filter(const In& in, NodeId s) const {
    return [&in, s](NodeId v) { return v == s || in.node_ok(v); };
  }
  // The A* potential from the tree, and the node filter that drops what cannot reach t.
  template <class D>
  auto potential() const {
    return [this, radius = tree_.radius()](NodeId x) {
      return static_cast<D>(tree_.settled(x) ? tree_.distance_to_target(x) : radius);
    };
  }
  template <class In>
  auto reachable(const In& in) const {
    return [this, &in, complete = tree_.complete()](NodeId x) {
      return (!complete || tree_.settled(x)) && in.node_ok(x);
    };
  }
  // Excludes the longest usable arcs of `arcs` that kept path `path` uses, until their length
  // exceeds `excess` (at least one, at most `batch`), and records them as the last batch.
  template <class In>
  void exclude_shared(const In& in, std::span<const ArcId> arcs, std::size_t path, double excess,
                      std::size_t batch);
  // For every kept path the last offered candidate p was rejected for, excludes just enough
  // shared arcs to bring p's similarity down to theta.
  template <class In>
  void exclude_for_dissimilarity(const In& in, PathView<Dist> p, std::size_t batch);
  template <class In>
  void protect_forced_arcs(const In& in, NodeId s, NodeId t);
  // exclude_for_dissimilarity, then puts back (for good) every batch that would cut s from t and
  // excludes the next arcs instead. Returns whether some arc was excluded.
  template <class In>
  bool exclude_keeping_connected(const In& in, PathView<Dist> p, NodeId s, NodeId t,
                                 std::size_t batch);
  // Whether t is reachable from s without the excluded arcs (ReachCheck, the tree's arcs first).
  template <class In>
  bool still_connected(const In& in, NodeId s, NodeId t);
  void set_state(ArcId a, ArcState s) {
    if (state_[a.index()] == usable) changed_.push_back(a);
    state_[a.index()] = s;
  }
  void clear_scratch();

  const G* g_;
  ReverseShortestPathTree<G, Dist> tree_;
  std::optional<AStar<G, Dist>> astar_;
  std::optional<AStar<G, double>> penalised_astar_;
  std::optional<KspEngine<G, Dist>> ksp_;
  KeptPaths<Dist> kept_;
  Path<Dist> candidate_;
  Path<double> penalised_candidate_;
  std::vector<std::uint8_t> state_;  // ArcState by arc
  std::vector<ArcId> changed_;       // arcs whose state is not `usable`
  std::vector<ArcId> last_batch_;
  std::vector<std::pair<double, std::uint32_t>> by_length_;  // (length, position in the path)
  std::vector<double> factor_;                               // penalty: weight factor by arc
  std::vector<ArcId> penalised_;
  std::vector<std::pair<std::uint64_t, std::size_t>> found_;  // penalty: path hash, times found
  ReachCheck<G> reach_;  // esx: the connectivity check's scratch
  std::size_t searches_ = 0;
  std::size_t nodes_touched_ = 0;
  bool tree_grown_ = false;
  bool budget_exhausted_ = false;
};

template <BidirectionalDigraph G, class Dist>
void AlternativesEngine<G, Dist>::clear_scratch() {
  for (ArcId a : changed_) state_[a.index()] = usable;
  changed_.clear();
  for (ArcId a : penalised_) factor_[a.index()] = 1.0;
  penalised_.clear();
  last_batch_.clear();
  searches_ = 0;
  nodes_touched_ = 0;
  tree_grown_ = false;
  budget_exhausted_ = false;
}

template <BidirectionalDigraph G, class Dist>
template <class In>
const KeptPaths<Dist>& AlternativesEngine<G, Dist>::run(const In& in, NodeId s, NodeId t,
                                                        const AlternativesOptions& o) {
  check_node(s, g_->num_nodes(), "source");
  check_node(t, g_->num_nodes(), "target");
  clear_scratch();
  // Arrays by arc grow with the graph: a SegmentGraph's arc count changes with its endpoints.
  if (state_.size() < g_->num_arcs()) state_.resize(g_->num_arcs(), usable);
  if (factor_.size() < g_->num_arcs()) factor_.resize(g_->num_arcs(), 1.0);
  kept_.reset(g_->num_arcs(), o);
  switch (o.method) {
    case AlternativesMethod::exact_filter:
      exact_filter(in, s, t, o);
      break;
    case AlternativesMethod::esx:
      esx(in, s, t, o);
      break;
    case AlternativesMethod::penalty:
      penalty(in, s, t, o);
      break;
  }
  kept_.finish();
  return kept_;
}

template <BidirectionalDigraph G, class Dist>
template <class In>
void AlternativesEngine<G, Dist>::exact_filter(const In& in, NodeId s, NodeId t,
                                               const AlternativesOptions& o) {
  if (!ksp_) ksp_.emplace(*g_, SameNode{}, g_->num_nodes());
  ksp_->reset(s, t);
  const KspInputs<decltype(in.w), decltype(in.arc_ok), decltype(in.node_ok)> ksp_in{in.w, in.arc_ok,
                                                                                    in.node_ok};
  while (!kept_.done()) {
    if (searches_ >= o.max_examined) {
      budget_exhausted_ = true;
      return;
    }
    const auto p = ksp_->next(ksp_in);
    const KShortestPathsStats& work = ksp_->stats();
    nodes_touched_ = work.forward_nodes + work.tree_nodes + work.search_nodes;
    if (!p) return;
    ++searches_;
    const PathView<Dist> path = ksp_->pool().view(*p);
    if (!kept_.within_stretch(path.cost)) return;  // costs only grow from here
    kept_.offer(path, in.length);
  }
}

template <BidirectionalDigraph G, class Dist>
template <class In>
bool AlternativesEngine<G, Dist>::offer_tree_path(const In& in, NodeId s, NodeId t) {
  ++searches_;
  tree_.start(in.w, t, in.arc_ok, tree_filter(in, s));
  tree_grown_ = true;
  if (!in.node_ok(t) && s != t) return false;
  const bool reached = tree_.settle(in.w, s, in.arc_ok, tree_filter(in, s));
  nodes_touched_ += tree_.settled_count();
  if (!reached) return false;
  tree_.path_from(s, candidate_);
  kept_.offer({candidate_.nodes, candidate_.arcs, candidate_.cost}, in.length);
  return true;
}

template <BidirectionalDigraph G, class Dist>
template <class In>
void AlternativesEngine<G, Dist>::exclude_shared(const In& in, std::span<const ArcId> arcs,
                                                 std::size_t path, double excess,
                                                 std::size_t batch) {
  by_length_.clear();
  for (std::uint32_t i = 0; i < arcs.size(); ++i) {
    const ArcId a = arcs[i];
    if (state_[a.index()] == usable && kept_.uses(a, path)) {
      by_length_.push_back({static_cast<double>(in.length(a)), i});
    }
  }
  // Longest first; equal lengths in path order.
  std::sort(by_length_.begin(), by_length_.end(), [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  double removed = 0;
  for (std::size_t i = 0; i < by_length_.size() && i < batch && (i == 0 || removed < excess); ++i) {
    const ArcId a = arcs[by_length_[i].second];
    set_state(a, excluded);
    last_batch_.push_back(a);
    removed += by_length_[i].first;
  }
}

template <BidirectionalDigraph G, class Dist>
template <class In>
void AlternativesEngine<G, Dist>::exclude_for_dissimilarity(const In& in, PathView<Dist> p,
                                                            std::size_t batch) {
  last_batch_.clear();
  for (std::size_t j = 0; j < kept_.size(); ++j) {
    if (!kept_.offered_violates(j)) continue;
    const double sim = kept_.offered_similarity(j);
    const double shorter = std::min(kept_.offered_length(), kept_.length(j));
    exclude_shared(in, p.arcs, j, (sim - kept_.theta()) * shorter, batch);
  }
}

template <BidirectionalDigraph G, class Dist>
template <class In>
void AlternativesEngine<G, Dist>::protect_forced_arcs(const In& in, NodeId s, NodeId t) {
  // From s forward while there is one way on, and into t backward while there is one way in:
  // excluding any of these arcs would cut s from t.
  auto only = [&](auto arcs, auto end_of) {
    ArcId one = ArcId::invalid();
    for (ArcId a : arcs) {
      if (!in.arc_ok(a) || !in.node_ok(end_of(a))) continue;
      if (one.valid()) return ArcId::invalid();
      one = a;
    }
    return one;
  };
  const std::size_t limit = g_->num_nodes();
  NodeId x = s;
  for (std::size_t step = 0; x != t && step < limit; ++step) {
    const ArcId a = only(g_->out_arcs(x), [&](ArcId b) { return g_->head(b); });
    if (!a.valid() || state_[a.index()] != usable) break;
    set_state(a, kept_for_good);
    x = g_->head(a);
  }
  x = t;
  for (std::size_t step = 0; x != s && step < limit; ++step) {
    const ArcId a = only(g_->in_arcs(x), [&](ArcId b) { return g_->tail(b); });
    if (!a.valid() || state_[a.index()] != usable) break;
    set_state(a, kept_for_good);
    x = g_->tail(a);
  }
}

template <BidirectionalDigraph G, class Dist>
template <class In>
bool AlternativesEngine<G, Dist>::still_connected(const In& in, NodeId s, NodeId t) {
  const auto arc_ok = [&](ArcId a) { return state_[a.index()] != excluded && in.arc_ok(a); };
  const auto tree_arc = [&](NodeId x) {
    return tree_.settled(x) ? tree_.next_arc(x) : ArcId::invalid();
  };
  return reach_.reaches(*g_, s, t, arc_ok, in.node_ok, tree_arc);
}

template <BidirectionalDigraph G, class Dist>
template <class In>
bool AlternativesEngine<G, Dist>::exclude_keeping_connected(const In& in, PathView<Dist> p,
                                                            NodeId s, NodeId t, std::size_t batch) {
  exclude_for_dissimilarity(in, p, batch);
  // A batch that cuts s from t is put back for good before searching: a search that fails would
  // scan everything s reaches, the depth-first check (tree arcs first) far less.
  while (!last_batch_.empty() && !still_connected(in, s, t)) {
    for (ArcId a : last_batch_) set_state(a, kept_for_good);
    exclude_for_dissimilarity(in, p, batch);
  }
  return !last_batch_.empty();
}

template <BidirectionalDigraph G, class Dist>
template <class In>
void AlternativesEngine<G, Dist>::esx(const In& in, NodeId s, NodeId t,
                                      const AlternativesOptions& o) {
  if (!offer_tree_path(in, s, t)) return;
  if (!astar_) astar_.emplace(*g_);
  protect_forced_arcs(in, s, t);
  auto arc_ok = [&](ArcId a) { return state_[a.index()] != excluded && in.arc_ok(a); };
  // Kept or not, the next search must differ from the last path p: searching unchanged would
  // find it again. A kept p is offered once more (rejected as identical to itself) so that the
  // exclusions come from p itself.
  PathView<Dist> p{candidate_.nodes, candidate_.arcs, candidate_.cost};
  kept_.offer(p, in.length);
  while (!kept_.done() && searches_ < o.max_iterations) {
    // Nothing left to exclude: only protected arcs are shared, no way to differ more.
    if (!exclude_keeping_connected(in, p, s, t, o.esx_batch)) break;
    ++searches_;
    // s and t are connected, so a search fails only at the stretch bound: nothing left within it.
    const bool found =
        astar_->run(in.w, potential<Dist>(), s, t, arc_ok, reachable(in), kept_.stretch_bound());
    nodes_touched_ += astar_->touched_count();
    if (!found) break;
    astar_->path(candidate_);
    p = {candidate_.nodes, candidate_.arcs, candidate_.cost};
    if (kept_.offer(p, in.length).kept && !kept_.done()) kept_.move_away_from_last();
  }
  budget_exhausted_ = !kept_.done() && searches_ >= o.max_iterations;
}

template <BidirectionalDigraph G, class Dist>
template <class In>
void AlternativesEngine<G, Dist>::penalty(const In& in, NodeId s, NodeId t,
                                          const AlternativesOptions& o) {
  auto penalise = [&](std::span<const ArcId> arcs) {
    for (ArcId a : arcs) {
      if (factor_[a.index()] == 1.0) penalised_.push_back(a);
      factor_[a.index()] *= 1.0 + o.penalty;
    }
  };
  if (!offer_tree_path(in, s, t)) return;
  penalise(candidate_.arcs);
  if (!penalised_astar_) penalised_astar_.emplace(*g_);
  auto weight = [&](ArcId a) { return static_cast<double>(in.w(a)) * factor_[a.index()]; };
  // Once one path has been found this many times, its own weights have grown by more than
  // max_stretch: a path avoiding all its arcs within the stretch bound would have come first,
  // and searching on only finds the same few paths again.
  const auto repeat_limit =
      static_cast<std::size_t>(std::ceil(std::log(o.max_stretch) / std::log1p(o.penalty)) + 1);
  found_.clear();
  auto found_again = [&](std::span<const ArcId> arcs) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the arc ids
    for (ArcId a : arcs) h = (h ^ a.value()) * 1099511628211ull;
    for (auto& [hash, count] : found_) {
      if (hash == h) return ++count >= repeat_limit;
    }
    found_.push_back({h, 1});
    return false;
  };
  found_again(candidate_.arcs);
  while (!kept_.done() && searches_ < o.max_iterations) {
    ++searches_;
    const bool found =
        penalised_astar_->run(weight, potential<double>(), s, t, in.arc_ok, reachable(in));
    nodes_touched_ += penalised_astar_->touched_count();
    if (!found) break;
    penalised_astar_->path(penalised_candidate_);
    const auto& arcs = penalised_candidate_.arcs;
    if (found_again(arcs)) break;
    Dist cost = Dist(0);
    for (ArcId a : arcs) cost += static_cast<Dist>(in.w(a));
    if (kept_.within_stretch(cost))
      kept_.offer({penalised_candidate_.nodes, arcs, cost}, in.length);
    penalise(arcs);
  }
  budget_exhausted_ = !kept_.done() && searches_ >= o.max_iterations;
}

}  // namespace dynroute::detail
