// Invariants of the alternatives methods (the first byte picks exact_filter, esx or penalty, theta
// and max_stretch, the second ESX's batch, the penalty and the iterations) on small graphs decoded
// from the bytes, with a length metric of their own for the similarity: every path valid and
// simple, the first a shortest path, stretch = cost / shortest cost within max_stretch, pairwise
// similarity (recomputed here from the definition) at most theta and equal to the reported matrix;
// exact_filter, when no two simple paths cost the same (the decoder's distinct-cost mode makes that
// certain) and its budget held, equals the greedy filter over the enumeration; a reused query
// object answers as a fresh one.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "fuzz/fuzz_support.hpp"
#include "fuzz/small_graph.hpp"
#include "support/random_graphs.hpp"

using namespace dynroute;

namespace {

// Shared length / length of the shorter path; 1 for equal arc lists of length 0, else 0 there.
double similarity(const std::vector<ArcId>& p, const std::vector<ArcId>& q,
                  const ArcArray<std::int64_t>& length) {
  std::int64_t common = 0, lp = 0, lq = 0;
  for (ArcId a : p) lp += length[a];
  for (ArcId a : q) lq += length[a];
  for (ArcId a : p) {
    if (std::find(q.begin(), q.end(), a) != q.end()) common += length[a];
  }
  const std::int64_t shorter = std::min(lp, lq);
  if (shorter == 0) return p == q ? 1.0 : 0.0;
  return static_cast<double>(common) / static_cast<double>(shorter);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const std::uint8_t method_byte = in.byte(), option_byte = in.byte();
  const fuzz::SmallQuery q = fuzz::decode_small_query(in);
  const auto node_ok = [&](NodeId v) { return static_cast<bool>(q.node_ok[v.index()]); };
  const auto arc_ok = [&](ArcId a) { return static_cast<bool>(q.arc_ok[a.index()]); };
  AlternativesOptions o;
  o.method = static_cast<AlternativesMethod>(method_byte % 3);
  o.k = 1 + q.k % 5;
  o.theta = 0.25 * (method_byte / 3 % 5);    // 0 .. 1
  o.max_stretch = 1.0 + (method_byte >> 5);  // 1 .. 8
  o.esx_batch = 1 + option_byte % 4;
  o.penalty = 0.25 * (1 + option_byte / 4 % 4);
  o.max_iterations = 1 + option_byte / 16 % 16;

  using Query = AlternativesQuery<StaticDigraph, std::int64_t>;
  Query query(q.wg.graph);
  const auto got = query.run(q.wg.weight, q.length, q.s, q.t, o, arc_ok, node_ok);
  Dijkstra<StaticDigraph, std::int64_t> dijkstra(q.wg.graph);
  const bool reachable = dijkstra.run(q.wg.weight, q.s, q.t, arc_ok, node_ok);
  FUZZ_CHECK(reachable == (got.size() > 0));
  if (!reachable) return 0;
  FUZZ_CHECK(got.size() <= o.k);
  FUZZ_CHECK(got[0].cost == dijkstra.target_cost());
  std::vector<std::vector<ArcId>> arcs;
  for (std::size_t i = 0; i < got.size(); ++i) {
    fuzz::check_path(q, got[i]);
    arcs.emplace_back(got[i].arcs.begin(), got[i].arcs.end());
    const double shortest = static_cast<double>(got[0].cost);
    if (shortest > 0) {
      FUZZ_CHECK(std::abs(got.stretch(i) - static_cast<double>(got[i].cost) / shortest) < 1e-9);
      FUZZ_CHECK(got.stretch(i) <= o.max_stretch + 1e-9);
    } else {
      FUZZ_CHECK(got[i].cost == 0);  // within max_stretch x 0
    }
  }
  for (std::size_t i = 0; i < got.size(); ++i) {
    for (std::size_t j = 0; j < got.size(); ++j) {
      if (i == j) continue;
      const double sim = similarity(arcs[i], arcs[j], q.length);
      FUZZ_CHECK(std::abs(got.similarity(i, j) - sim) < 1e-9);
      FUZZ_CHECK(sim <= o.theta + 1e-9);
    }
  }
  const Alternatives<std::int64_t> first = got.to_owned();
  // The query object reused (the reverse query, then this one again) gives what a fresh one does.
  Query fresh(q.wg.graph);
  const auto reverse = query.run(q.wg.weight, q.length, q.t, q.s, o, arc_ok, node_ok).to_owned();
  const auto reverse_fresh =
      fresh.run(q.wg.weight, q.length, q.t, q.s, o, arc_ok, node_ok).to_owned();
  FUZZ_CHECK(reverse.paths == reverse_fresh.paths);
  FUZZ_CHECK(query.run(q.wg.weight, q.length, q.s, q.t, o, arc_ok, node_ok).to_owned().paths ==
             first.paths);

  if (o.method != AlternativesMethod::exact_filter || got.budget_exhausted()) return 0;
  auto all = testing::all_simple_paths(q.wg, q.s, q.t, arc_ok, node_ok);
  std::sort(all.begin(), all.end());
  for (std::size_t i = 1; i < all.size(); ++i) {
    if (all[i].first == all[i - 1].first) return 0;  // ties: the definition allows several answers
  }
  std::vector<std::vector<ArcId>> kept;
  for (const auto& [cost, path] : all) {
    if (kept.size() == o.k) break;
    if (static_cast<double>(cost) > o.max_stretch * static_cast<double>(all[0].first)) break;
    bool dissimilar = true;
    for (const auto& k : kept) dissimilar = dissimilar && similarity(path, k, q.length) <= o.theta;
    if (dissimilar) kept.push_back(path);
  }
  FUZZ_CHECK(kept == arcs);
  return 0;
}
