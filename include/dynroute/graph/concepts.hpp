// The graph-layer concepts: topology (Digraph, BidirectionalDigraph) and what searches take beside
// it (ArcWeights metrics, arc and node filters). Topology never holds weights.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <ranges>
#include <type_traits>

#include "dynroute/core/ids.hpp"

namespace dynroute {

// A directed graph with dense node ids [0, num_nodes()) and arc ids [0, num_arcs()).
// out_arcs(v) is a range of ArcId; head(a)/tail(a) are the arc's ends. All O(1).
template <class G>
concept Digraph = requires(const G& g, NodeId v, ArcId a) {
  { g.num_nodes() } -> std::convertible_to<std::size_t>;
  { g.num_arcs() } -> std::convertible_to<std::size_t>;
  { g.out_arcs(v) } -> std::ranges::input_range;
  requires std::same_as<std::ranges::range_value_t<decltype(g.out_arcs(v))>, ArcId>;
  { g.head(a) } -> std::same_as<NodeId>;
  { g.tail(a) } -> std::same_as<NodeId>;
};

// A Digraph that also lists the arcs entering each node (needed for backward searches).
template <class G>
concept BidirectionalDigraph = Digraph<G> && requires(const G& g, NodeId v) {
  { g.in_arcs(v) } -> std::ranges::input_range;
  requires std::same_as<std::ranges::range_value_t<decltype(g.in_arcs(v))>, ArcId>;
};

// A metric: anything callable with an ArcId that returns a number (an ArcArray<W>, a lambda, ...).
template <class W>
concept ArcWeights = std::invocable<const W&, ArcId> &&
    std::is_arithmetic_v<std::remove_cvref_t<std::invoke_result_t<const W&, ArcId>>>;

template <ArcWeights W>
using weight_t = std::remove_cvref_t<std::invoke_result_t<const W&, ArcId>>;

// The one rule for distance types: what a metric's weights sum to is std::int64_t for integer
// weights and double otherwise. Free functions (shortest_path, k_shortest_paths, alternatives)
// return this type; query objects take it as their Dist parameter (default double), since their
// metric is passed per query and may change between queries.
template <ArcWeights W>
using distance_for_t = std::conditional_t<std::is_integral_v<weight_t<W>>, std::int64_t, double>;

// Predicates: true means the arc (node) may be used.
template <class F>
concept ArcFilter = std::predicate<const F&, ArcId>;
template <class F>
concept NodeFilter = std::predicate<const F&, NodeId>;

// The filter that lets everything through (compiles away).
struct AllowAll {
  constexpr bool operator()(ArcId) const noexcept { return true; }
  constexpr bool operator()(NodeId) const noexcept { return true; }
};

}  // namespace dynroute
