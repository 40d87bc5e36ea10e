// KeptPaths: the alternatives kept so far by an alternatives query, their pairwise similarities
// and stretch, and one bit per kept path on every arc it uses (ksp/alternatives.hpp).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "dynroute/ksp/alternatives_types.hpp"
#include "dynroute/ksp/detail/path_pool.hpp"

namespace dynroute::detail {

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
      throw InvalidArgument("alternatives: arc " + to_string(a) + " has length " +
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

}  // namespace dynroute::detail
