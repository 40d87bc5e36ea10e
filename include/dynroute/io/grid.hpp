// Generated instances: the R x C grid and the splitmix64 weight rule shared with the text readers.
//
// Contract
//   make_grid(R, C): nodes r*C + c (0-based), 4-neighbour arcs in both directions. Arc order: for
//   each node in id order, its neighbours up, left, right, down (those that exist). Each undirected
//   pair {u, v} has the same weight both ways, splitmix_weight(u, v) in [1, 1000]. Checked: R, C >=
//   1 and R*C within the 32-bit id range.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/random.hpp"
#include "dynroute/graph/weighted_graph.hpp"

namespace dynroute::io {

// w = 1 + x % 1000 where x is the splitmix64 finalizer of a * 0x9E3779B97F4A7C15 + b, with
// a = min(u, v), b = max(u, v) as numbered in the input (unsigned 64-bit, wrapping).
constexpr std::uint32_t splitmix_weight(std::uint64_t u, std::uint64_t v) noexcept {
  const std::uint64_t a = std::min(u, v);
  const std::uint64_t b = std::max(u, v);
  const std::uint64_t x =
      dynroute::detail::splitmix64_finalizer(a * dynroute::detail::splitmix64_gamma + b);
  return static_cast<std::uint32_t>(1 + x % 1000);
}

inline WeightedGraph<std::uint32_t> make_grid(std::size_t rows, std::size_t cols) {
  if (rows == 0 || cols == 0) {
    throw InvalidArgument("make_grid: " + std::to_string(rows) + "x" + std::to_string(cols) +
                          " has no nodes; rows and columns must be >= 1");
  }
  if (rows > 0xFFFFFFF0ULL / cols) {
    throw InvalidArgument("make_grid: " + std::to_string(rows) + "x" + std::to_string(cols) +
                          " exceeds the 32-bit node id range");
  }
  std::vector<ArcEnds> arcs;
  std::vector<std::uint32_t> weights;
  arcs.reserve(4 * rows * cols);
  weights.reserve(4 * rows * cols);
  auto add = [&](std::size_t u, std::size_t v) {
    arcs.push_back({NodeId(static_cast<std::uint32_t>(u)), NodeId(static_cast<std::uint32_t>(v))});
    weights.push_back(splitmix_weight(u, v));
  };
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const std::size_t u = r * cols + c;
      if (r > 0) add(u, u - cols);
      if (c > 0) add(u, u - 1);
      if (c + 1 < cols) add(u, u + 1);
      if (r + 1 < rows) add(u, u + cols);
    }
  }
  return make_weighted_graph<std::uint32_t>(rows * cols, arcs, weights);
}

}  // namespace dynroute::io
