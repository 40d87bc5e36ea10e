// Benchmark instances shared by the files under bench/: generated grids, and the shared data sets
// (../shared, found as in the tests; a missing file skips that benchmark with a message).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "dynroute/dynroute.hpp"
#include "plain_dijkstra.hpp"

namespace dynroute::bench {

inline const WeightedGraph<std::uint32_t>& grid(std::size_t side) {
  static std::map<std::size_t, std::unique_ptr<WeightedGraph<std::uint32_t>>> cache;
  auto& slot = cache[side];
  if (!slot) slot = std::make_unique<WeightedGraph<std::uint32_t>>(io::make_grid(side, side));
  return *slot;
}

template <class W>
PlainCsr<W> to_plain(const StaticDigraph& g, const ArcArray<W>& weight) {
  PlainCsr<W> p;
  p.first_out.push_back(0);
  for (std::uint32_t v = 0; v < g.num_nodes(); ++v) {
    for (ArcId a : g.out_arcs(NodeId(v))) {
      p.head.push_back(g.head(a).value());
      p.weight.push_back(weight[a]);
    }
    p.first_out.push_back(static_cast<std::uint32_t>(p.head.size()));
  }
  return p;
}

inline PlainCsr<std::uint32_t> to_plain(const WeightedGraph<std::uint32_t>& wg) {
  return to_plain(wg.graph, wg.weight);
}

inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("DYNROUTE_SHARED_DIR"); env != nullptr && *env != '\0')
    return env;
  return DYNROUTE_SHARED_DIR;
}

// The NY topology (PACE, splitmix weights), decompressed once with xz; nullptr if unavailable.
inline const io::TextGraph* new_york() {
  static std::unique_ptr<io::TextGraph> ny = [] {
    const auto xz = shared_dir() / "data/roadgraphs/dimacs9_pace16/NY.gr.xz";
    if (!std::filesystem::exists(xz)) return std::unique_ptr<io::TextGraph>();
    const auto out = std::filesystem::temp_directory_path() / "dynroute-bench-NY.gr";
    const std::string cmd = "xz -dc '" + xz.string() + "' > '" + out.string() + "'";
    if (std::system(cmd.c_str()) != 0) return std::unique_ptr<io::TextGraph>();
    auto g = std::make_unique<io::TextGraph>(io::read_pace(out.string()));
    std::filesystem::remove(out);
    return g;
  }();
  return ny.get();
}

}  // namespace dynroute::bench
