// The DIMACS and PACE readers (the first byte picks one), then a search on what they read. A file
// of a few bytes must never make the reader allocate more than its bytes can describe (libFuzzer's
// -rss_limit_mb and -malloc_limit_mb catch that), and a graph that parses must have every arc
// inside the node range and a search that terminates.
#include <cstdint>
#include <string>

#include "dynroute/io/text_graph.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "fuzz/fuzz_support.hpp"

using namespace dynroute;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const bool pace = in.byte() % 2 == 1;
  const std::string_view text = in.rest();
  fuzz::accepts([&] {
    const io::TextGraph tg =
        pace ? io::parse_pace(text, "fuzz.gr") : io::parse_dimacs(text, "fuzz.gr");
    const auto& g = tg.weighted.graph;
    FUZZ_CHECK(g.num_nodes() > 0);
    for (std::uint32_t a = 0; a < g.num_arcs(); ++a) {
      FUZZ_CHECK(g.tail(ArcId(a)).index() < g.num_nodes());
      FUZZ_CHECK(g.head(ArcId(a)).index() < g.num_nodes());
    }
    if (pace) FUZZ_CHECK(g.num_arcs() % 2 == 0);  // each edge is two arcs
    Dijkstra<StaticDigraph, std::uint64_t> search(g);
    const NodeId t(static_cast<std::uint32_t>(g.num_nodes() - 1));
    if (search.run(tg.weighted.weight, NodeId(0), t)) {
      std::uint64_t sum = 0;
      for (ArcId a : search.path().arcs) sum += tg.weighted.weight[a];
      FUZZ_CHECK(sum == search.target_cost());
    }
  });
  return 0;
}
