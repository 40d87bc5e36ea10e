// Alternatives that differ: up to k s-t paths that do not share too much of each other.
//
// Contract
//   alternatives(g, w, s, t, options) returns the shortest path first, then further simple paths,
//   each with pairwise similarity to every earlier one at most options.theta, where
//   similarity(p, q) = (length shared by p and q) / (length of the shorter of p, q), measured with
//   `length` (the metric itself by default): the definition of k shortest paths with limited
//   overlap (Chondrogiannis, Bouros, Gamper, Leser, VLDB J. 2020). Every result carries the
//   pairwise similarity matrix and each path's stretch (cost / cost of the shortest).
//   Methods:
//     exact_filter  the exact answer by definition: walk the k shortest simple paths in cost order
//                   (KShortestPathsGenerator) and keep each one that is dissimilar enough to all
//                   kept so far. Stops after options.max_examined paths (budget_exhausted is then
//                   true and the result may hold fewer than k paths). Exact, but on big graphs
//                   with many near-equal paths the budget runs out first.
//     esx           edge-subset exclusion (the ESX heuristic of the same paper): repeatedly take
//     the
//                   shortest path of the graph minus excluded arcs; if too similar to a kept path,
//                   exclude the shared arcs of the most similar kept path in order of decreasing
//                   length, a batch at a time (options.esx_batch of them), and search again; a
//                   batch whose exclusion cuts s from t is put back and never excluded again.
//     penalty       the penalty method: after each search multiply the weight of every arc of the
//                   found path by (1 + options.penalty); keep the path if dissimilar enough and
//                   within options.max_stretch. options.max_iterations searches at most.
//   Results are deterministic (the searches are). Paths longer than options.max_stretch times the
//   shortest are never returned (by any method).
//   Checked: k >= 1, 0 <= theta <= 1, penalty > 0, max_stretch >= 1, ids, weights.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/search/bidirectional.hpp"

namespace dynroute {

enum class AlternativesMethod { exact_filter, esx, penalty };

struct AlternativesOptions {
  AlternativesMethod method = AlternativesMethod::esx;
  std::size_t k = 3;
  double theta = 0.5;                 // maximum pairwise similarity
  double max_stretch = 10.0;          // maximum cost / shortest cost
  std::size_t max_examined = 100000;  // exact_filter: paths examined at most
  std::size_t esx_batch = 8;          // esx: arcs excluded per rejected candidate
  double penalty = 0.5;               // penalty: weight factor 1 + penalty per use
  std::size_t max_iterations = 200;   // esx and penalty: searches at most
};

template <class Dist>
struct Alternatives {
  std::vector<Path<Dist>> paths;                // paths[0] is a shortest path
  std::vector<Dist> costs;                      // under the original weights
  std::vector<double> stretch;                  // costs[i] / costs[0]
  std::vector<std::vector<double>> similarity;  // pairwise, 1 on the diagonal
  std::size_t searches = 0;                     // shortest-path searches or paths examined
  bool budget_exhausted = false;
};

// similarity(p, q) as defined above, with arc lengths from `length`.
template <ArcWeights L, class Dist>
double path_similarity(const Path<Dist>& p, const Path<Dist>& q, const L& length);

template <BidirectionalDigraph G, ArcWeights W, ArcWeights L>
Alternatives<distance_for_t<W>> alternatives(const G& g, const W& w, const L& length, NodeId s,
                                             NodeId t, const AlternativesOptions& options);

template <BidirectionalDigraph G, ArcWeights W>
Alternatives<distance_for_t<W>> alternatives(const G& g, const W& w, NodeId s, NodeId t,
                                             const AlternativesOptions& options) {
  return alternatives(g, w, w, s, t, options);
}

const char* to_string(AlternativesMethod m) noexcept;
AlternativesMethod parse_alternatives_method(const std::string& name);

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

namespace detail {

template <class Dist, class L>
class AlternativesBuilder {
 public:
  AlternativesBuilder(const L& length, const AlternativesOptions& o) : length_(length), o_(o) {}

  // Keeps p if dissimilar enough to every kept path and within the stretch bound.
  bool offer(const Path<Dist>& p) {
    if (!out.paths.empty()) {
      if (static_cast<double>(p.cost) > o_.max_stretch * static_cast<double>(out.costs[0])) {
        return false;
      }
      for (const auto& q : out.paths) {
        if (q.arcs == p.arcs || path_similarity(p, q, length_) > o_.theta) return false;
      }
    }
    out.paths.push_back(p);
    out.costs.push_back(p.cost);
    return true;
  }
  // The index of the kept path most similar to p.
  std::size_t most_similar(const Path<Dist>& p) const {
    std::size_t best = 0;
    double best_sim = -1;
    for (std::size_t i = 0; i < out.paths.size(); ++i) {
      const double sim = path_similarity(p, out.paths[i], length_);
      if (sim > best_sim) best_sim = sim, best = i;
    }
    return best;
  }
  bool done() const { return out.paths.size() >= o_.k; }
  Alternatives<Dist> finish() {
    const std::size_t n = out.paths.size();
    out.similarity.assign(n, std::vector<double>(n, 1.0));
    for (std::size_t i = 0; i < n; ++i) {
      out.stretch.push_back(out.costs[0] > Dist(0) ? static_cast<double>(out.costs[i]) /
                                                         static_cast<double>(out.costs[0])
                                                   : 1.0);
      for (std::size_t j = i + 1; j < n; ++j) {
        out.similarity[i][j] = out.similarity[j][i] =
            path_similarity(out.paths[i], out.paths[j], length_);
      }
    }
    return std::move(out);
  }

  Alternatives<Dist> out;

 private:
  const L& length_;
  const AlternativesOptions& o_;
};

template <class Dist, class P, class W>
Dist path_cost(const P& p, const W& w) {
  Dist c = Dist(0);
  for (ArcId a : p.arcs) c += static_cast<Dist>(w(a));
  return c;
}

}  // namespace detail

template <BidirectionalDigraph G, ArcWeights W, ArcWeights L>
Alternatives<distance_for_t<W>> alternatives(const G& g, const W& w, const L& length, NodeId s,
                                             NodeId t, const AlternativesOptions& o) {
  using Dist = distance_for_t<W>;
  if (o.k == 0) throw InvalidArgument("alternatives: k is 0; ask for at least one path");
  if (!(o.theta >= 0.0 && o.theta <= 1.0)) {
    throw InvalidArgument("alternatives: theta " + detail::number_to_string(o.theta) +
                          " is outside [0, 1]");
  }
  if (!(o.max_stretch >= 1.0)) {
    throw InvalidArgument("alternatives: max_stretch " + detail::number_to_string(o.max_stretch) +
                          " is below 1");
  }
  if (o.method == AlternativesMethod::penalty && !(o.penalty > 0.0)) {
    throw InvalidArgument("alternatives: penalty " + detail::number_to_string(o.penalty) +
                          " must be > 0");
  }
  detail::AlternativesBuilder<Dist, L> b(length, o);

  if (o.method == AlternativesMethod::exact_filter) {
    KShortestPathsGenerator gen(g, w, s, t);
    while (!b.done()) {
      if (b.out.searches >= o.max_examined) {
        b.out.budget_exhausted = true;
        break;
      }
      auto p = gen.next();
      if (!p) break;
      ++b.out.searches;
      if (!b.out.costs.empty() &&
          static_cast<double>(p->cost) > o.max_stretch * static_cast<double>(b.out.costs[0])) {
        break;  // costs only grow from here
      }
      b.offer(*p);
    }
    return b.finish();
  }

  if (o.method == AlternativesMethod::esx) {
    BidirectionalDijkstra<G, Dist> search(g);
    // 0: usable, 1: excluded, 2: protected (excluding it cut s from t once, so it stays).
    std::vector<std::uint8_t> state(g.num_arcs(), 0);
    std::vector<ArcId> last_batch;
    auto arc_ok = [&](ArcId a) { return state[a.index()] != 1; };
    while (!b.done() && b.out.searches < o.max_iterations) {
      ++b.out.searches;
      auto p = search.shortest_path(w, s, t, arc_ok);
      if (!p) {
        if (last_batch.empty()) break;
        for (ArcId a : last_batch) state[a.index()] = 2;  // undo the batch that disconnected s, t
        last_batch.clear();
        continue;
      }
      if (!b.out.costs.empty() &&
          static_cast<double>(p->cost) > o.max_stretch * static_cast<double>(b.out.costs[0])) {
        break;  // every later candidate is at least as long
      }
      if (b.offer(*p)) continue;
      // Exclude the longest arcs that p shares with its most similar kept path.
      const auto& q = b.out.paths[b.most_similar(*p)];
      std::vector<ArcId> qa(q.arcs);
      std::sort(qa.begin(), qa.end());
      std::vector<ArcId> shared;
      for (ArcId a : p->arcs) {
        if (state[a.index()] == 0 && std::binary_search(qa.begin(), qa.end(), a)) {
          shared.push_back(a);
        }
      }
      if (shared.empty()) break;  // only protected arcs are shared: no way to differ more
      std::stable_sort(shared.begin(), shared.end(), [&](ArcId x, ArcId y) {
        return static_cast<double>(length(x)) > static_cast<double>(length(y));
      });
      shared.resize(std::min(shared.size(), o.esx_batch));
      for (ArcId a : shared) state[a.index()] = 1;
      last_batch = std::move(shared);
    }
    b.out.budget_exhausted = !b.done() && b.out.searches >= o.max_iterations;
    return b.finish();
  }

  // Penalty method.
  std::vector<double> factor(g.num_arcs(), 1.0);
  auto penalised = [&](ArcId a) { return static_cast<double>(w(a)) * factor[a.index()]; };
  BidirectionalDijkstra<G, double> psearch(g);
  while (!b.done() && b.out.searches < o.max_iterations) {
    ++b.out.searches;
    auto p = psearch.shortest_path(penalised, s, t);
    if (!p) break;
    Path<Dist> real{p->nodes, p->arcs, detail::path_cost<Dist>(*p, w)};
    b.offer(real);
    for (ArcId a : p->arcs) factor[a.index()] *= 1.0 + o.penalty;
  }
  b.out.budget_exhausted = !b.done() && b.out.searches >= o.max_iterations;
  return b.finish();
}

}  // namespace dynroute
