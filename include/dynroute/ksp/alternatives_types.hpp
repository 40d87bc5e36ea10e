// What an alternatives query is asked and what it answers: the methods, AlternativesOptions,
// the owning Alternatives and the AlternativesView a query returns, path_similarity. The query
// itself, and the contract of every method, is in ksp/alternatives.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"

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
  // esx and penalty: searches at most (docs/design-notes.md: why 50).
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
                   bool budget_exhausted, std::size_t nodes_touched = 0)
      : paths_(paths),
        stretch_(stretch),
        similarity_(similarity),
        stride_(stride),
        searches_(searches),
        nodes_touched_(nodes_touched),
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
  // The work of the query: nodes its searches touched (settled by its tree, labelled by its A*
  // searches), for benchmarks and tuning.
  std::size_t nodes_touched() const noexcept { return nodes_touched_; }
  Alternatives<Dist> to_owned() const;

 private:
  detail::PooledPaths<Dist> paths_;
  std::span<const double> stretch_;
  std::span<const double> similarity_;
  std::size_t stride_;
  std::size_t searches_;
  std::size_t nodes_touched_;
  bool budget_exhausted_;
};

// similarity(p, q) as defined above, with arc lengths from `length`.
template <ArcWeights L, class Dist>
double path_similarity(const Path<Dist>& p, const Path<Dist>& q, const L& length);

const char* to_string(AlternativesMethod m) noexcept;
AlternativesMethod parse_alternatives_method(const std::string& name);

namespace detail {

void check_alternatives_options(const AlternativesOptions& o);

}  // namespace detail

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

}  // namespace detail

}  // namespace dynroute
