// SegmentGraph: the graph an edge-to-segment query runs on. It is a BidirectionalDigraph view of
// g with two added nodes, a super source and a super target, and one added arc per endpoint: from
// the super source to each source, weighted by its start offset, and from each target to the
// super target, weighted by its end offset. Paths from the super source to the super target are
// exactly the paths from some source to some target, with both offsets in their cost, so every
// single-pair algorithm (k shortest paths, alternatives) answers the several-to-several question
// unchanged. Used by KShortestPathsQuery and AlternativesQuery; Dijkstra and the reverse tree seed
// their searches with the endpoints directly.
//
// Contract
//   Node ids: g's, then n (super source) and n + 1 (super target). Arc ids: g's, then m + i for
//   source i and m + |sources| + j for target j. assign() checks the endpoints (ids in range,
//   offsets >= 0 and finite, no node twice on one side; InvalidArgument otherwise) and costs
//   O(|sources| + |targets| + the previous assignment's). The wrappers below lift a metric, a
//   length and the filters of g onto the view: added arcs are always allowed, added nodes and the
//   sources are exempt from the node filter (a vehicle is on its source already), and added arcs
//   have length 0. trim() turns a view path back into a path of g.
#pragma once

#include <cmath>
#include <cstdint>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

namespace detail {

// A range of arc ids: the ids of `first`, then those of `second`.
template <class R>
class JoinedArcs {
  using Inner = decltype(std::declval<const R&>().begin());

 public:
  class iterator {
   public:
    using value_type = ArcId;
    using difference_type = std::ptrdiff_t;
    using iterator_category = std::forward_iterator_tag;
    iterator() = default;
    iterator(Inner a, Inner a_end, IdRange<ArcId>::iterator b) : a_(a), a_end_(a_end), b_(b) {}
    ArcId operator*() const { return a_ != a_end_ ? ArcId(*a_) : *b_; }
    iterator& operator++() {
      if (a_ != a_end_) {
        ++a_;
      } else {
        ++b_;
      }
      return *this;
    }
    iterator operator++(int) {
      iterator old = *this;
      ++*this;
      return old;
    }
    friend bool operator==(const iterator& x, const iterator& y) {
      return x.a_ == y.a_ && x.b_ == y.b_;
    }

   private:
    Inner a_{}, a_end_{};
    IdRange<ArcId>::iterator b_{};
  };

  JoinedArcs(R first, IdRange<ArcId> second) : first_(first), second_(second) {}
  iterator begin() const { return {first_.begin(), first_.end(), second_.begin()}; }
  iterator end() const { return {first_.end(), first_.end(), second_.end()}; }

 private:
  R first_;
  IdRange<ArcId> second_;
};

}  // namespace detail

template <BidirectionalDigraph G, class Dist>
class SegmentGraph {
  using OutRange = decltype(std::declval<const G&>().out_arcs(NodeId()));
  using InRange = decltype(std::declval<const G&>().in_arcs(NodeId()));
  static constexpr std::uint32_t none = ~std::uint32_t{0};

 public:
  explicit SegmentGraph(const G& g)
      : g_(&g),
        n_(g.num_nodes()),
        m_(g.num_arcs()),
        entry_(g.num_nodes(), none),
        exit_(g.num_nodes(), none) {}

  void assign(std::span<const Endpoint<Dist>> sources, std::span<const Endpoint<Dist>> targets) {
    clear();
    add(sources, "source", entry_);
    num_sources_ = ends_.size();
    add(targets, "target", exit_);
  }

  std::size_t num_nodes() const noexcept { return n_ + 2; }
  std::size_t num_arcs() const noexcept { return m_ + ends_.size(); }
  NodeId super_source() const noexcept { return NodeId(static_cast<std::uint32_t>(n_)); }
  NodeId super_target() const noexcept { return NodeId(static_cast<std::uint32_t>(n_ + 1)); }
  const G& base() const noexcept { return *g_; }
  std::size_t base_arcs() const noexcept { return m_; }
  std::size_t base_nodes() const noexcept { return n_; }
  bool is_source(NodeId v) const noexcept { return v.index() < n_ && entry_[v.index()] != none; }

  detail::JoinedArcs<OutRange> out_arcs(NodeId v) const {
    if (v.index() >= n_) {
      return {OutRange{}, v == super_source() ? added(0, num_sources_) : added(0, 0)};
    }
    const std::uint32_t x = exit_[v.index()];
    return {g_->out_arcs(v), x == none ? added(0, 0) : added(x, x + 1)};
  }
  detail::JoinedArcs<InRange> in_arcs(NodeId v) const {
    if (v.index() >= n_) {
      return {InRange{}, v == super_target() ? added(num_sources_, ends_.size()) : added(0, 0)};
    }
    const std::uint32_t x = entry_[v.index()];
    return {g_->in_arcs(v), x == none ? added(0, 0) : added(x, x + 1)};
  }
  NodeId head(ArcId a) const noexcept {
    if (a.index() < m_) return g_->head(a);
    const std::size_t i = a.index() - m_;
    return i < num_sources_ ? ends_[i] : super_target();
  }
  NodeId tail(ArcId a) const noexcept {
    if (a.index() < m_) return g_->tail(a);
    const std::size_t i = a.index() - m_;
    return i < num_sources_ ? super_source() : ends_[i];
  }
  Dist offset(ArcId added_arc) const noexcept { return offsets_[added_arc.index() - m_]; }

  // A path of the view (super source to super target) as the path of g it stands for.
  PathView<Dist> trim(PathView<Dist> p) const noexcept {
    return {p.nodes.subspan(1, p.nodes.size() - 2), p.arcs.subspan(1, p.arcs.size() - 2), p.cost};
  }

 private:
  IdRange<ArcId> added(std::size_t first, std::size_t last) const noexcept {
    return {static_cast<std::uint32_t>(m_ + first), static_cast<std::uint32_t>(m_ + last)};
  }
  // Also right after an assign() that threw part-way (num_sources_ may not be set then).
  void clear() noexcept {
    for (NodeId v : ends_) entry_[v.index()] = exit_[v.index()] = none;
    ends_.clear();
    offsets_.clear();
    num_sources_ = 0;
  }
  void add(std::span<const Endpoint<Dist>> ends, const char* role,
           std::vector<std::uint32_t>& slot) {
    for (std::size_t i = 0; i < ends.size(); ++i) {
      const Endpoint<Dist>& e = ends[i];
      detail::check_node(e.node, n_, role);
      detail::check_offset(e, i, role);
      if (slot[e.node.index()] != none) {
        throw InvalidArgument(std::string(role) + " node " + to_string(e.node) +
                              " is listed twice; give each node once");
      }
      slot[e.node.index()] = static_cast<std::uint32_t>(ends_.size());
      ends_.push_back(e.node);
      offsets_.push_back(e.offset);
    }
  }

  const G* g_;
  std::size_t n_, m_;
  std::vector<std::uint32_t> entry_;  // by node: index of the added arc into it, or none
  std::vector<std::uint32_t> exit_;   // by node: index of the added arc out of it, or none
  std::vector<NodeId> ends_;          // by added arc: its node in g
  std::vector<Dist> offsets_;         // by added arc: its weight
  std::size_t num_sources_ = 0;
};

// g's metric on the view: added arcs weigh their offsets.
template <BidirectionalDigraph G, class Dist, ArcWeights W>
struct SegmentWeights {
  const SegmentGraph<G, Dist>* graph;
  const W* base;
  Dist operator()(ArcId a) const {
    return a.index() < graph->base_arcs() ? static_cast<Dist>((*base)(a)) : graph->offset(a);
  }
};

// g's length on the view: added arcs have length 0.
template <BidirectionalDigraph G, class Dist, ArcWeights L>
struct SegmentLengths {
  const SegmentGraph<G, Dist>* graph;
  const L* base;
  double operator()(ArcId a) const {
    return a.index() < graph->base_arcs() ? static_cast<double>((*base)(a)) : 0.0;
  }
};

template <BidirectionalDigraph G, class Dist, ArcFilter AF>
struct SegmentArcFilter {
  const SegmentGraph<G, Dist>* graph;
  AF base;
  bool operator()(ArcId a) const { return a.index() >= graph->base_arcs() || base(a); }
};

template <BidirectionalDigraph G, class Dist, NodeFilter NF>
struct SegmentNodeFilter {
  const SegmentGraph<G, Dist>* graph;
  NF base;
  bool operator()(NodeId v) const {
    return v.index() >= graph->base_nodes() || graph->is_source(v) || base(v);
  }
};

}  // namespace dynroute
