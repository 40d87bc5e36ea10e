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
//                   scan all s reaches; on Ingolstadt21 that was a third of ESX's search work),
//                   and so are, from the start, the forced arcs out of s and into t.
//                   On Ingolstadt21 (1,000 pairs, k = 3, theta 0.5) this found 2,913 paths at a
//                   mean stretch of 1.64 in 3.3 searches a query; excluding a fixed 8 longest
//                   shared arcs of the most similar path found 2,484 (stretch 1.76, 7.6).
//     penalty       after each search multiply the weight of every arc of the found path by
//                   (1 + options.penalty); keep the path if dissimilar enough. Stops early once
//                   one path has been found ceil(log(max_stretch) / log(1 + penalty)) + 1 times
//                   (by then a path avoiding all its arcs within the stretch bound would have
//                   come first; Cologne3's pairs have one or two paths, and without this rule
//                   each query ran all max_iterations searches).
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

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/astar.hpp"
#include "dynroute/search/reverse_tree.hpp"
#include "dynroute/search/segment_graph.hpp"

namespace dynroute {

enum class AlternativesMethod { exact_filter, esx, penalty };

struct AlternativesOptions {
  AlternativesMethod method = AlternativesMethod::esx;
  std::size_t k = 3;
  double theta = 0.5;                 // maximum pairwise similarity
  double max_stretch = 10.0;          // maximum cost / shortest cost
  std::size_t max_examined = 100000;  // exact_filter: paths examined at most
  std::size_t esx_batch = 4;          // esx: arcs excluded at most per violated kept path
  double penalty = 0.5;               // penalty: weight factor 1 + penalty per use
  // esx and penalty: searches at most. On Ingolstadt21 and Cologne3 (1,000 pairs each, k = 3)
  // 50 found exactly the paths 200 did; it bounds the worst query (11 ms with 200) to ~50 searches.
  std::size_t max_iterations = 50;
};

inline constexpr std::size_t max_alternatives = 64;

template <class Dist>
struct Alternatives {
  std::vector<Path<Dist>> paths;                // paths[0] is a shortest path
  std::vector<Dist> costs;                      // under the original weights
  std::vector<double> stretch;                  // costs[i] / costs[0]
  std::vector<std::vector<double>> similarity;  // pairwise, 1 on the diagonal
  std::size_t searches = 0;                     // shortest-path searches or paths examined
  bool budget_exhausted = false;
};

// One query's alternatives, as views into the query object (valid until its next query).
template <class Dist>
class AlternativesView {
 public:
  AlternativesView(detail::PooledPaths<Dist> paths, std::span<const double> stretch,
                   std::span<const double> similarity, std::size_t stride, std::size_t searches,
                   bool budget_exhausted)
      : paths_(paths),
        stretch_(stretch),
        similarity_(similarity),
        stride_(stride),
        searches_(searches),
        budget_exhausted_(budget_exhausted) {}

  std::size_t size() const noexcept { return paths_.size(); }
  PathView<Dist> operator[](std::size_t i) const { return paths_[i]; }
  Dist cost(std::size_t i) const noexcept { return paths_.cost(i); }
  double stretch(std::size_t i) const noexcept { return stretch_[i]; }
  double similarity(std::size_t i, std::size_t j) const noexcept {
    return similarity_[i * stride_ + j];
  }
  std::size_t searches() const noexcept { return searches_; }
  bool budget_exhausted() const noexcept { return budget_exhausted_; }
  Alternatives<Dist> to_owned() const;

 private:
  detail::PooledPaths<Dist> paths_;
  std::span<const double> stretch_;
  std::span<const double> similarity_;
  std::size_t stride_;
  std::size_t searches_;
  bool budget_exhausted_;
};

// similarity(p, q) as defined above, with arc lengths from `length`.
template <ArcWeights L, class Dist>
double path_similarity(const Path<Dist>& p, const Path<Dist>& q, const L& length);

const char* to_string(AlternativesMethod m) noexcept;
AlternativesMethod parse_alternatives_method(const std::string& name);

namespace detail {

template <class W, class L, class AF, class NF>
struct AlternativesInputs {
  const W& w;
  const L& length;
  const AF& arc_ok;
  const NF& node_ok;
};

// The kept paths, their pairwise similarities and stretch, with one bit per kept path on every
// arc it uses, so a candidate's similarity to all kept paths costs one pass over its arcs.
template <class Dist>
class KeptPaths {
 public:
  struct Offer {
    bool kept;
    std::size_t most_similar;  // the kept path the candidate shares most with
  };

  void reset(std::size_t num_arcs, const AlternativesOptions& o);
  template <class L>
  Offer offer(PathView<Dist> p, const L& length);
  bool within_stretch(Dist cost) const noexcept {
    return pool_.size() == 0 ||
           static_cast<double>(cost) <= max_stretch_ * static_cast<double>(pool_.cost(0));
  }
  // The largest cost a path may have (max_stretch times the shortest), as a search bound.
  Dist stretch_bound() const noexcept {
    const double b = max_stretch_ * static_cast<double>(pool_.cost(0));
    if constexpr (std::is_integral_v<Dist>) {
      return b >= 9.0e18 ? std::numeric_limits<Dist>::max() : static_cast<Dist>(std::floor(b));
    } else {
      return b;
    }
  }
  bool uses(ArcId a, std::size_t path) const noexcept { return (bits_[a.index()] >> path) & 1u; }
  // Of the last offer: the candidate's length and its similarity to kept path j.
  double offered_length() const noexcept { return offered_length_; }
  double offered_similarity(std::size_t j) const noexcept { return shared_[j]; }
  bool offered_violates(std::size_t j) const noexcept { return violates_[j] != 0; }
  double length(std::size_t j) const noexcept { return length_[j]; }
  double theta() const noexcept { return theta_; }
  // Makes the last kept path the one the last offer violates (as if a copy of it had just been
  // offered), so that exclusions move the next search away from it.
  void move_away_from_last() noexcept {
    const std::size_t last = pool_.size() - 1;
    std::fill(violates_.begin(), violates_.begin() + static_cast<std::ptrdiff_t>(last), 0);
    violates_[last] = 1;
    shared_[last] = 1.0;
    offered_length_ = length_[last];
  }
  bool done() const noexcept { return pool_.size() >= k_; }
  std::size_t size() const noexcept { return pool_.size(); }
  void finish();
  const PathPool<Dist>& pool() const noexcept { return pool_; }
  std::span<const std::uint32_t> ids() const noexcept { return {ids_.data(), ids_.size()}; }
  std::span<const double> stretch() const noexcept { return stretch_; }
  std::span<const double> similarity() const noexcept { return similarity_; }
  std::size_t stride() const noexcept { return k_; }

 private:
  static double overlap(double shared, double a, double b, bool identical) noexcept {
    const double shorter = std::min(a, b);
    if (shorter <= 0) return identical ? 1.0 : 0.0;
    return shared / shorter;
  }
  std::size_t k_ = 0;
  double theta_ = 0, max_stretch_ = 1;
  double offered_length_ = 0;
  PathPool<Dist> pool_;
  std::vector<std::uint64_t> bits_;  // by arc: bit i set if kept path i uses it
  std::vector<double> length_;       // by kept path
  std::vector<double> shared_;  // of the last offer: shared length, then similarity, by kept path
  std::vector<std::uint8_t> violates_;  // of the last offer: identical or too similar
  std::vector<double> similarity_;      // k x k, row-major
  std::vector<double> stretch_;
  std::vector<std::uint32_t> ids_;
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
  // Whether t is reachable from s without the excluded arcs (depth first, tree arcs first).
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
  std::vector<std::pair<std::uint64_t, std::size_t>> found_;
  std::vector<std::uint32_t> visit_;  // esx: == visit_stamp_ if the connectivity check saw it
  std::uint32_t visit_stamp_ = 0;
  std::vector<NodeId> stack_;  // penalty: path hash, times found
  std::size_t searches_ = 0;
  bool budget_exhausted_ = false;
};

void check_alternatives_options(const AlternativesOptions& o);

}  // namespace detail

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
    detail::check_alternatives_options(o);
    const detail::AlternativesInputs<W, L, AF, NF> in{w, length, arc_ok, node_ok};
    return view(plain_, plain_.run(in, s, t, o), nullptr, nullptr);
  }

  template <ArcWeights W, ArcWeights L, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  AlternativesView<Dist> run(const W& w, const L& length, std::span<const Endpoint<Dist>> sources,
                             std::span<const Endpoint<Dist>> targets, const AlternativesOptions& o,
                             const AF& arc_ok = {}, const NF& node_ok = {}) {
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

 private:
  template <class Engine>
  static AlternativesView<Dist> view(const Engine& engine, const detail::KeptPaths<Dist>& kept,
                                     const void* context,
                                     typename detail::PooledPaths<Dist>::TrimFn trim) {
    return AlternativesView<Dist>(
        detail::PooledPaths<Dist>(&kept.pool(), kept.ids(), context, trim), kept.stretch(),
        kept.similarity(), kept.stride(), engine.searches(), engine.budget_exhausted());
  }

  const G* g_;
  detail::AlternativesEngine<G, Dist> plain_;
  std::optional<Segment> segment_graph_;  // made on the first edge-to-segment query
  std::optional<detail::AlternativesEngine<Segment, Dist>> segment_;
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

// ---------------------------------------------------------------------------------------------
// Implementation

inline const char* to_string(AlternativesMethod m) noexcept {
  switch (m) {
    case AlternativesMethod::exact_filter:
      return "exact_filter";
    case AlternativesMethod::esx:
      return "esx";
    case AlternativesMethod::penalty:
      return "penalty";
  }
  return "?";
}

inline AlternativesMethod parse_alternatives_method(const std::string& name) {
  for (auto m :
       {AlternativesMethod::exact_filter, AlternativesMethod::esx, AlternativesMethod::penalty}) {
    if (name == to_string(m)) return m;
  }
  throw InvalidArgument("unknown alternatives method '" + name +
                        "'; expected exact_filter, esx or penalty");
}

template <ArcWeights L, class Dist>
double path_similarity(const Path<Dist>& p, const Path<Dist>& q, const L& length) {
  auto total = [&](const Path<Dist>& x) {
    double sum = 0;
    for (ArcId a : x.arcs) sum += static_cast<double>(length(a));
    return sum;
  };
  std::vector<ArcId> pa(p.arcs), qa(q.arcs);
  std::sort(pa.begin(), pa.end());
  std::sort(qa.begin(), qa.end());
  std::vector<ArcId> shared;
  std::set_intersection(pa.begin(), pa.end(), qa.begin(), qa.end(), std::back_inserter(shared));
  double common = 0;
  for (ArcId a : shared) common += static_cast<double>(length(a));
  const double shorter = std::min(total(p), total(q));
  if (shorter <= 0) return p.arcs == q.arcs ? 1.0 : 0.0;
  return common / shorter;
}

template <class Dist>
Alternatives<Dist> AlternativesView<Dist>::to_owned() const {
  Alternatives<Dist> out;
  const std::size_t n = size();
  out.similarity.assign(n, std::vector<double>(n, 1.0));
  for (std::size_t i = 0; i < n; ++i) {
    out.paths.push_back((*this)[i].to_path());
    out.costs.push_back(cost(i));
    out.stretch.push_back(stretch(i));
    for (std::size_t j = 0; j < n; ++j) out.similarity[i][j] = similarity(i, j);
  }
  out.searches = searches_;
  out.budget_exhausted = budget_exhausted_;
  return out;
}

namespace detail {

inline void check_alternatives_options(const AlternativesOptions& o) {
  if (o.k == 0) throw InvalidArgument("alternatives: k is 0; ask for at least one path");
  if (o.k > max_alternatives) {
    throw InvalidArgument("alternatives: k " + std::to_string(o.k) + " exceeds the maximum of " +
                          std::to_string(max_alternatives));
  }
  if (!(o.theta >= 0.0 && o.theta <= 1.0)) {
    throw InvalidArgument("alternatives: theta " + number_to_string(o.theta) +
                          " is outside [0, 1]");
  }
  if (!(o.max_stretch >= 1.0)) {
    throw InvalidArgument("alternatives: max_stretch " + number_to_string(o.max_stretch) +
                          " is below 1");
  }
  if (o.method == AlternativesMethod::penalty && !(o.penalty > 0.0)) {
    throw InvalidArgument("alternatives: penalty " + number_to_string(o.penalty) + " must be > 0");
  }
}

template <class Dist>
void KeptPaths<Dist>::reset(std::size_t num_arcs, const AlternativesOptions& o) {
  for (std::uint32_t p = 0; p < pool_.size(); ++p) {
    for (ArcId a : pool_.arcs(p)) bits_[a.index()] = 0;
  }
  // Grown, never shrunk: a SegmentGraph's arc count changes with its endpoints.
  if (bits_.size() < num_arcs) bits_.resize(num_arcs, 0);
  pool_.clear();
  k_ = o.k;
  theta_ = o.theta;
  max_stretch_ = o.max_stretch;
  length_.clear();
  shared_.assign(k_, 0.0);
  violates_.assign(k_, 0);
  similarity_.assign(k_ * k_, 1.0);
  stretch_.clear();
  ids_.clear();
}

template <class Dist>
template <class L>
typename KeptPaths<Dist>::Offer KeptPaths<Dist>::offer(PathView<Dist> p, const L& length) {
  const std::size_t n = pool_.size();
  std::fill(shared_.begin(), shared_.begin() + static_cast<std::ptrdiff_t>(n), 0.0);
  double total = 0;
  for (ArcId a : p.arcs) {
    const double len = static_cast<double>(length(a));
    if (!(len >= 0) || !std::isfinite(len)) {  // a NaN length made every similarity NaN
      throw InvalidArgument("alternatives: arc " + std::to_string(a.value()) + " has length " +
                            dynroute::detail::number_to_string(len) +
                            "; lengths must be finite and >= 0");
    }
    total += len;
    for (std::uint64_t bits = bits_[a.index()]; bits != 0; bits &= bits - 1) {
      shared_[static_cast<std::size_t>(std::countr_zero(bits))] += len;
    }
  }
  offered_length_ = total;
  Offer out{true, 0};
  double most = -1;
  for (std::size_t j = 0; j < n; ++j) {
    const auto q = pool_.arcs(static_cast<std::uint32_t>(j));
    const bool identical = std::equal(p.arcs.begin(), p.arcs.end(), q.begin(), q.end());
    const double sim = overlap(shared_[j], total, length_[j], identical);
    shared_[j] = sim;
    if (sim > most) most = sim, out.most_similar = j;
    violates_[j] = identical || sim > theta_;
    if (violates_[j]) out.kept = false;
  }
  if (!out.kept) return out;
  pool_.start(p.nodes.front());
  for (std::size_t i = 0; i < p.arcs.size(); ++i) pool_.extend(p.arcs[i], Dist(0), p.nodes[i + 1]);
  pool_.close(p.cost, -1);
  for (ArcId a : p.arcs) bits_[a.index()] |= std::uint64_t{1} << n;
  length_.push_back(total);
  for (std::size_t j = 0; j < n; ++j)
    similarity_[n * k_ + j] = similarity_[j * k_ + n] = shared_[j];
  return out;
}

template <class Dist>
void KeptPaths<Dist>::finish() {
  const double shortest = pool_.size() == 0 ? 0.0 : static_cast<double>(pool_.cost(0));
  for (std::uint32_t i = 0; i < pool_.size(); ++i) {
    stretch_.push_back(shortest > 0 ? static_cast<double>(pool_.cost(i)) / shortest : 1.0);
    ids_.push_back(i);
  }
}

template <BidirectionalDigraph G, class Dist>
void AlternativesEngine<G, Dist>::clear_scratch() {
  for (ArcId a : changed_) state_[a.index()] = usable;
  changed_.clear();
  for (ArcId a : penalised_) factor_[a.index()] = 1.0;
  penalised_.clear();
  last_batch_.clear();
  searches_ = 0;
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
  if (!in.node_ok(t) && s != t) return false;
  if (!tree_.settle(in.w, s, in.arc_ok, tree_filter(in, s))) return false;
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
  if (visit_.size() < g_->num_nodes()) visit_.resize(g_->num_nodes(), 0);
  if (++visit_stamp_ == 0) {  // wrapped: clear and start again
    std::fill(visit_.begin(), visit_.end(), 0);
    visit_stamp_ = 1;
  }
  auto enter = [&](ArcId a) {
    const NodeId x = g_->head(a);
    if (state_[a.index()] == excluded || !in.arc_ok(a) || visit_[x.index()] == visit_stamp_ ||
        !in.node_ok(x)) {
      return;
    }
    visit_[x.index()] = visit_stamp_;
    stack_.push_back(x);
  };
  stack_.clear();
  stack_.push_back(s);
  visit_[s.index()] = visit_stamp_;
  while (!stack_.empty()) {
    const NodeId x = stack_.back();
    stack_.pop_back();
    if (x == t) return true;
    // Depth first, the tree's arc last so that it is taken first: usually straight to t.
    const ArcId tree_arc = tree_.settled(x) ? tree_.next_arc(x) : ArcId::invalid();
    for (ArcId a : g_->out_arcs(x)) {
      if (a != tree_arc) enter(a);
    }
    if (tree_arc.valid()) enter(tree_arc);
  }
  return false;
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
    if (!astar_->run(in.w, potential<Dist>(), s, t, arc_ok, reachable(in), kept_.stretch_bound())) {
      break;
    }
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
    if (!penalised_astar_->run(weight, potential<double>(), s, t, in.arc_ok, reachable(in))) break;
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

}  // namespace detail

}  // namespace dynroute
