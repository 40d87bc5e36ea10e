// Needs ../shared: the DIMACS road topologies (PACE format, xz-compressed), decompressed here with
// the xz tool. Checks the reader's counts against the data README and the NY query of the issue.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "dynroute/dynroute.hpp"
#include "support/shared_data.hpp"

namespace test_roadgraphs {

using namespace dynroute;
namespace fs = std::filesystem;

namespace {

fs::path decompress(const std::string& name) {
  const fs::path out =
      fs::temp_directory_path() / ("dynroute-" + std::to_string(::getpid()) + "-" + name);
  const fs::path in =
      dynroute::testing::shared_path("data/roadgraphs/dimacs9_pace16/" + name + ".xz");
  const std::string cmd = "xz -dc '" + in.string() + "' > '" + out.string() + "'";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0,
                  "failed: " << cmd << " (apt-get install xz-utils)");
  return out;
}

}  // namespace

TEST_CASE("NY: counts as in the data README, and 1 -> 84336 costs 294715") {
  const fs::path file = decompress("NY.gr");
  const io::TextGraph ny = io::read_pace(file.string());
  fs::remove(file);
  CHECK(ny.weighted.graph.num_nodes() == 264346);
  CHECK(ny.weighted.graph.num_arcs() == 2 * 365050);
  const NodeId s(1 - ny.first_id), t(84336 - ny.first_id);
  Dijkstra<StaticDigraph, std::int64_t> dij(ny.weighted.graph);
  const auto p = dij.shortest_path(ny.weighted.weight, s, t);
  REQUIRE(p);
  CHECK(p->cost == 294715);
  BidirectionalDijkstra<StaticDigraph, std::int64_t> bd(ny.weighted.graph);
  const auto q = bd.shortest_path(ny.weighted.weight, s, t);
  REQUIRE(q);
  CHECK(q->cost == 294715);
}

TEST_CASE("COL: counts as in the data README") {
  const fs::path file = decompress("COL.gr");
  const io::TextGraph col = io::read_pace(file.string());
  fs::remove(file);
  CHECK(col.weighted.graph.num_nodes() == 435666);
  CHECK(col.weighted.graph.num_arcs() == 2 * 521200);
}

TEST_CASE("NY: k = 10 from 1 to 84336 gives the issue's cost list") {
  const fs::path file = decompress("NY.gr");
  const io::TextGraph ny = io::read_pace(file.string());
  fs::remove(file);
  const auto r =
      k_shortest_paths(ny.weighted.graph, ny.weighted.weight, NodeId(0), NodeId(84335), 10);
  CHECK(r.costs == std::vector<std::int64_t>{294715, 294724, 294733, 294737, 294742, 294742, 294746,
                                             294751, 294754, 294755});
}

}  // namespace test_roadgraphs
