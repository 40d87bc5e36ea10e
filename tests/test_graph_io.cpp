// The graph layer and the text readers: CSR build, reverse view, memory budget, DIMACS/PACE/grid,
// and their bad-input matrix.
#include <doctest/doctest.h>

#include <random>
#include <set>
#include <string>

#include "dynroute/dynroute.hpp"
#include "support/random_graphs.hpp"

namespace test_graph_io {

using namespace dynroute;

static_assert(Digraph<StaticDigraph>);
static_assert(BidirectionalDigraph<StaticDigraph>);
static_assert(Digraph<ReverseView<StaticDigraph>>);
static_assert(BidirectionalDigraph<ReverseView<StaticDigraph>>);
static_assert(ArcWeights<ArcArray<float>>);
static_assert(!std::is_convertible_v<NodeId, ArcId>);
static_assert(!std::is_convertible_v<std::uint32_t, NodeId>);

TEST_CASE("StaticDigraph keeps every input arc, in input order per tail") {
  std::mt19937_64 rng(1);
  for (int round = 0; round < 500; ++round) {
    std::uniform_int_distribution<std::uint32_t> nn(1, 12);
    const std::uint32_t n = nn(rng);
    std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
    std::vector<ArcEnds> arcs(std::uniform_int_distribution<std::size_t>(0, 40)(rng));
    for (auto& a : arcs) a = {NodeId(pick(rng)), NodeId(pick(rng))};
    std::vector<ArcId> where;
    const StaticDigraph g(n, arcs, &where);
    REQUIRE(g.num_nodes() == n);
    REQUIRE(g.num_arcs() == arcs.size());
    std::set<std::uint32_t> ids;
    for (std::size_t i = 0; i < arcs.size(); ++i) {
      CHECK(g.tail(where[i]) == arcs[i].tail);
      CHECK(g.head(where[i]) == arcs[i].head);
      ids.insert(where[i].value());
      // Arcs of one tail keep their input order.
      if (i > 0) {
        for (std::size_t j = 0; j < i; ++j) {
          if (arcs[j].tail == arcs[i].tail) CHECK(where[j] < where[i]);
        }
      }
    }
    CHECK(ids.size() == arcs.size());
    std::size_t out_total = 0, in_total = 0;
    for (std::uint32_t v = 0; v < n; ++v) {
      for (ArcId a : g.out_arcs(NodeId(v))) {
        CHECK(g.tail(a) == NodeId(v));
        ++out_total;
      }
      for (ArcId a : g.in_arcs(NodeId(v))) {
        CHECK(g.head(a) == NodeId(v));
        ++in_total;
      }
      const ReverseView<StaticDigraph> r(g);
      for (ArcId a : r.out_arcs(NodeId(v))) CHECK(r.tail(a) == NodeId(v));
    }
    CHECK(out_total == arcs.size());
    CHECK(in_total == arcs.size());
  }
}

TEST_CASE("topology plus one float weight fits in 32 bytes per arc") {
  const auto wg = io::make_grid(300, 300);
  const std::size_t bytes = wg.graph.memory_bytes() + wg.graph.num_arcs() * sizeof(float);
  const double per_arc = static_cast<double>(bytes) / static_cast<double>(wg.graph.num_arcs());
  MESSAGE("grid 300x300: " << per_arc << " bytes per arc (topology + float weight)");
  CHECK(per_arc <= 32.0);
}

TEST_CASE("StaticDigraph rejects endpoints out of range, naming them") {
  const std::vector<ArcEnds> arcs = {{NodeId(0), NodeId(1)}, {NodeId(1), NodeId(5)}};
  CHECK_THROWS_WITH_AS(StaticDigraph(3, arcs),
                       "StaticDigraph: arc 1 has endpoint 5, but the graph has 3 nodes",
                       InvalidArgument);
  const std::vector<ArcEnds> unset = {{NodeId(0), NodeId::invalid()}};
  CHECK_THROWS_WITH_AS(StaticDigraph(3, unset),
                       "StaticDigraph: arc 0 has endpoint <invalid>, but the graph has 3 nodes",
                       InvalidArgument);
}

TEST_CASE("splitmix weights follow the published formula") {
  // Recomputed by hand from the formula for (0, 1): symmetric and in [1, 1000].
  CHECK(io::splitmix_weight(0, 1) == io::splitmix_weight(1, 0));
  for (std::uint64_t u = 0; u < 50; ++u) {
    for (std::uint64_t v = 0; v < 50; ++v) {
      const auto w = io::splitmix_weight(u, v);
      CHECK(w >= 1);
      CHECK(w <= 1000);
    }
  }
  std::uint64_t x = 0 * 0x9E3779B97F4A7C15ULL + 1;
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ULL;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBULL;
  x ^= x >> 31;
  CHECK(io::splitmix_weight(1, 0) == 1 + x % 1000);
}

TEST_CASE("make_grid: ids r*C + c, 4-neighbour, both directions, symmetric weights") {
  const auto wg = io::make_grid(3, 4);
  CHECK(wg.graph.num_nodes() == 12);
  CHECK(wg.graph.num_arcs() == 2 * (3 * 3 + 2 * 4));
  for (std::uint32_t a = 0; a < wg.graph.num_arcs(); ++a) {
    const ArcId arc(a);
    const auto u = wg.graph.tail(arc).value(), v = wg.graph.head(arc).value();
    const bool horizontal = u / 4 == v / 4 && (u + 1 == v || v + 1 == u);
    const bool vertical = u + 4 == v || v + 4 == u;
    CHECK((horizontal || vertical));
    CHECK(wg.weight[arc] == io::splitmix_weight(u, v));
  }
  CHECK_THROWS_WITH_AS(io::make_grid(0, 5),
                       "make_grid: 0x5 has no nodes; rows and columns must be >= 1",
                       InvalidArgument);
}

TEST_CASE("DIMACS reader") {
  const std::string text =
      "c a tiny graph\n"
      "p sp 3 3\n"
      "a 1 2 7\n"
      "a 2 3 0\n"
      "a 1 3 9\n";
  const io::TextGraph tg = io::parse_dimacs(text, "tiny.gr");
  CHECK(tg.first_id == 1);
  CHECK(tg.weighted.graph.num_nodes() == 3);
  CHECK(tg.weighted.graph.num_arcs() == 3);
  const auto p = shortest_path(tg.weighted.graph, tg.weighted.weight, NodeId(0), NodeId(2));
  REQUIRE(p);
  CHECK(p->cost == 7);
}

TEST_CASE("PACE reader: both directions, splitmix weights from the file's ids") {
  const std::string text = "c x\np tw 3 2\n1 2\n2 3\n";
  const io::TextGraph tg = io::parse_pace(text, "tiny.gr");
  CHECK(tg.weighted.graph.num_arcs() == 4);
  const auto p = shortest_path(tg.weighted.graph, tg.weighted.weight, NodeId(2), NodeId(0));
  REQUIRE(p);
  CHECK(p->cost ==
        static_cast<std::int64_t>(io::splitmix_weight(1, 2)) + io::splitmix_weight(2, 3));
}

TEST_CASE("bad-input matrix for the text readers: each error names file:line and the value") {
  struct Case {
    const char* name;
    bool pace;
    std::string text;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"negative weight", false, "p sp 2 1\na 1 2 -5\n",
       "g.gr:2: weight -5 is outside [0, 4294967295]"},
      {"weight not a number", false, "p sp 2 1\na 1 2 x\n", "g.gr:2: weight 'x' is not an integer"},
      {"id out of range", false, "p sp 2 1\na 1 3 4\n", "g.gr:2: node id 3 is out of range [1, 2]"},
      {"id zero", false, "p sp 2 1\na 0 1 4\n", "g.gr:2: node id 0 is out of range [1, 2]"},
      {"empty graph", false, "c nothing\np sp 0 0\n",
       "g.gr:2: empty graph: the problem line announces 0 nodes"},
      {"no problem line", false, "c only comments\n",
       "g.gr: no problem line 'p sp <nodes> <edges>'"},
      {"arc before problem line", false, "a 1 2 3\n",
       "g.gr:1: 'a' line before the problem line 'p sp <nodes> <edges>'"},
      {"second problem line", false, "p sp 2 0\np sp 2 0\n",
       "g.gr:2: second problem line (the first is on line 1)"},
      {"malformed problem line", false, "p sp two 1\n",
       "g.gr:1: malformed problem line; expected 'p sp <nodes> <edges>'"},
      {"wrong problem kind", false, "p tw 2 1\n",
       "g.gr:1: malformed problem line; expected 'p sp <nodes> <edges>'"},
      {"arc count mismatch", false, "p sp 2 2\na 1 2 3\n",
       "g.gr:1: the problem line announces 2 arcs, but the file has 1"},
      {"short arc line", false, "p sp 2 1\na 1 2\n",
       "g.gr:2: malformed arc line; expected 'a <tail> <head> <weight>'"},
      {"unknown line type", false, "p sp 2 1\nx 1 2 3\n",
       "g.gr:2: unexpected line type 'x'; expected 'c', 'p' or 'a'"},
      {"pace edge count", true, "p tw 3 1\n1 2\n2 3\n",
       "g.gr:1: the problem line announces 1 edges, but the file has 2"},
      {"pace bad id", true, "p tw 3 1\n1 q\n",
       "g.gr:2: node id 'q' is not an integer; expected '<u> <v>'"},
      {"pace short line", true, "p tw 3 1\n1\n", "g.gr:2: malformed edge line; expected '<u> <v>'"},
      // Found by fuzzing: these headers made the reader reserve (or allocate) gigabytes for a few
      // bytes of input, and std::bad_alloc escaped instead of a ParseError.
      {"pace header announcing 365 M edges", true, "p tw 6 365051148",
       "g.gr:1: the problem line announces 365051148 edges, but the file has 0"},
      {"dimacs header announcing 365 M arcs", false, "p sp 1 365051148",
       "g.gr:1: the problem line announces 365051148 arcs, but the file has 0"},
      {"pace header announcing 264 M nodes", true, "p tw 264434346 1\n9 1\n",
       "g.gr:1: the problem line announces 264434346 nodes; the limit is 33554432 "
       "(TextGraphLimits::max_nodes)"},
      // Found by our fuzzer (tests/fuzz/corpus/text_graph/timeout_unnamed_nodes): 17 bytes
      // announcing 30 M nodes made the reader and a search allocate 1.8 GB.
      {"dimacs header announcing 30 M unnamed nodes", false, "c\np sp 30043644 0",
       "g.gr:2: the problem line announces 30043644 nodes, but 17 bytes can name at most 10 of "
       "them (plus 65536 unnamed: TextGraphLimits::max_unnamed_nodes)"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    if (c.pace) {
      CHECK_THROWS_WITH_AS(io::parse_pace(c.text, "g.gr"), c.message.c_str(), ParseError);
    } else {
      CHECK_THROWS_WITH_AS(io::parse_dimacs(c.text, "g.gr"), c.message.c_str(), ParseError);
    }
  }
  try {
    io::parse_dimacs("p sp 2 1\n\na 1 9 1\n", "where.gr");
    FAIL("no exception");
  } catch (const ParseError& e) {
    CHECK(e.source() == "where.gr");
    CHECK(e.line() == 3);
  }
  CHECK_THROWS_WITH_AS(io::read_dimacs("/nonexistent/x.gr"), "/nonexistent/x.gr: cannot open file",
                       ParseError);
  // A caller may raise the node limit; a file then reads as before.
  CHECK(io::parse_pace("p tw 40 1\n1 2\n", "g.gr", {.max_nodes = 40}).weighted.graph.num_nodes() ==
        40);
  CHECK_THROWS_AS(io::parse_pace("p tw 41 1\n1 2\n", "g.gr", {.max_nodes = 40}), ParseError);
}

}  // namespace test_graph_io
