// Query objects reused for many queries allocate nothing once their arrays have grown: this binary
// replaces the global operator new to count every allocation, warms each query object up on 1,000
// random pairs of a 30 x 30 grid, then requires zero allocations over the same 1,000 queries again
// (and over 1,000 repeats of one query after its first).
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "dynroute/dynroute.hpp"

// GCC 12 warns that the replaced operator delete frees what std::allocator obtained from the
// replaced operator new: both are ours and use malloc/free, which is what it cannot see.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<std::size_t> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++allocations;
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace dynroute;

namespace {

struct Fixture {
  WeightedGraph<std::uint32_t> wg = io::make_grid(30, 30);
  std::vector<std::pair<NodeId, NodeId>> pairs;
  // The edge-to-segment form of pair i: s 40 units into its edge, t or its neighbour as target.
  std::vector<std::vector<Endpoint<std::int64_t>>> sources, targets;
  Fixture() {
    std::mt19937_64 rng(2024);
    std::uniform_int_distribution<std::uint32_t> pick(0, 899);
    while (pairs.size() < 1000) {
      const NodeId s(pick(rng)), t(pick(rng));
      if (s == t) continue;
      pairs.emplace_back(s, t);
      sources.push_back({{s, 40}});
      targets.push_back({{t, 0}, {wg.graph.head(*wg.graph.out_arcs(t).begin()), 15}});
    }
  }
};

// Allocations made by run(i) over all pairs, after one warm-up pass.
template <class Run>
std::size_t allocations_after_warm_up(std::size_t count, Run&& run) {
  for (std::size_t i = 0; i < count; ++i) run(i);
  const std::size_t before = allocations.load();
  for (std::size_t i = 0; i < count; ++i) run(i);
  return allocations.load() - before;
}

// Allocations made by 999 repeats of run(0) after its first.
template <class Run>
std::size_t allocations_after_first(Run&& run) {
  run(0);
  const std::size_t before = allocations.load();
  for (int i = 0; i < 999; ++i) run(0);
  return allocations.load() - before;
}

}  // namespace

TEST_CASE("the allocation counter counts (control)") {
  const std::size_t before = allocations.load();
  std::vector<int> v(10);
  CHECK(allocations.load() == before + 1);
  // A query that returns an owning Path allocates each time: the counter sees it.
  const Fixture f;
  Dijkstra<StaticDigraph, std::int64_t> dijkstra(f.wg.graph);
  CHECK(allocations_after_warm_up(100, [&](std::size_t i) {
          REQUIRE(dijkstra.shortest_path(f.wg.weight, f.pairs[i].first, f.pairs[i].second));
        }) >= 100);
}

TEST_CASE("searches allocate nothing after warm-up") {
  const Fixture f;
  Dijkstra<StaticDigraph, std::int64_t> dijkstra(f.wg.graph);
  BidirectionalDijkstra<StaticDigraph, std::int64_t> bidirectional(f.wg.graph);
  Path<std::int64_t> path;
  const auto& sources = f.sources;
  const auto& targets = f.targets;
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          REQUIRE(dijkstra.run(f.wg.weight, f.pairs[i].first, f.pairs[i].second));
          dijkstra.path(path);
        }) == 0);
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          REQUIRE(dijkstra.run(f.wg.weight, sources[i], targets[i]));
          dijkstra.path(path);
        }) == 0);
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          REQUIRE(bidirectional.run(f.wg.weight, f.pairs[i].first, f.pairs[i].second));
          bidirectional.path(path);
        }) == 0);
  AStar<StaticDigraph, std::int64_t> astar(f.wg.graph);
  auto zero = [](NodeId) { return 0; };
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          REQUIRE(astar.run(f.wg.weight, zero, f.pairs[i].first, f.pairs[i].second));
          astar.path(path);
        }) == 0);
  ReverseShortestPathTree<StaticDigraph, std::int64_t> tree(f.wg.graph);
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          tree.start(f.wg.weight, std::span<const Endpoint<std::int64_t>>(targets[i]));
          REQUIRE(tree.settle(f.wg.weight, f.pairs[i].first));
          tree.path_from(f.pairs[i].first, path);
        }) == 0);
}

TEST_CASE("k shortest paths queries allocate nothing after warm-up") {
  const Fixture f;
  KShortestPathsQuery<StaticDigraph, std::int64_t> query(f.wg.graph);
  const auto& sources = f.sources;
  const auto& targets = f.targets;
  for (std::size_t k : {1, 3, 10}) {
    CAPTURE(k);
    CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
            REQUIRE(query.run(f.wg.weight, f.pairs[i].first, f.pairs[i].second, k).size() == k);
          }) == 0);
    CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
            REQUIRE(query.run(f.wg.weight, sources[i], targets[i], k).size() == k);
          }) == 0);
    CHECK(allocations_after_first([&](std::size_t i) {
            REQUIRE(query.run(f.wg.weight, f.pairs[i].first, f.pairs[i].second, k).size() == k);
          }) == 0);
  }
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          auto paths = query.enumerate(f.wg.weight, f.pairs[i].first, f.pairs[i].second);
          for (int j = 0; j < 5; ++j) REQUIRE(paths.next().has_value());
        }) == 0);
  CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
          auto paths = query.enumerate(f.wg.weight, sources[i], targets[i]);
          for (int j = 0; j < 5; ++j) REQUIRE(paths.next().has_value());
        }) == 0);
}

TEST_CASE("alternatives queries allocate nothing after warm-up, every method") {
  const Fixture f;
  AlternativesQuery<StaticDigraph, std::int64_t> query(f.wg.graph);
  const auto& sources = f.sources;
  const auto& targets = f.targets;
  for (auto method :
       {AlternativesMethod::exact_filter, AlternativesMethod::esx, AlternativesMethod::penalty}) {
    CAPTURE(to_string(method));
    AlternativesOptions o;
    o.method = method;
    o.k = 3;
    o.max_examined = 2000;
    CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
            REQUIRE(query.run(f.wg.weight, f.wg.weight, f.pairs[i].first, f.pairs[i].second, o)
                        .size() >= 1);
          }) == 0);
    CHECK(allocations_after_warm_up(1000, [&](std::size_t i) {
            REQUIRE(query.run(f.wg.weight, f.wg.weight, sources[i], targets[i], o).size() >= 1);
          }) == 0);
  }
}
