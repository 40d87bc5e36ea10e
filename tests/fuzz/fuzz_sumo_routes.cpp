// The SUMO demand reader as the drivers call it: one or two files (split at the first NUL byte,
// the first read as an additional file) against a small net. What it returns must keep its
// contract: departures finite, non-negative and sorted; ids unique; every edge of a route in the
// net; a route's ends are its first and last edge.
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "dynroute/io/sumo_routes.hpp"
#include "fuzz/fuzz_support.hpp"
#include "fuzz/net_fixture.hpp"

using namespace dynroute;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::vector<io::DemandText> files;
  const std::size_t cut = bytes.find('\0');
  if (cut == std::string::npos) {
    files.push_back({bytes, "fuzz.rou.xml"});
  } else {
    files.push_back({bytes.substr(0, cut), "fuzz.add.xml"});
    files.push_back({bytes.substr(cut + 1), "fuzz.rou.xml"});
  }
  const road::RoadNetwork& net = fuzz::fixture_net();
  fuzz::accepts([&] {
    const std::vector<io::Demand> demand = io::parse_sumo_demand(files, net);
    std::set<std::string> ids;
    for (std::size_t i = 0; i < demand.size(); ++i) {
      const io::Demand& d = demand[i];
      FUZZ_CHECK(std::isfinite(d.depart) && d.depart >= 0);
      if (i > 0) FUZZ_CHECK(demand[i - 1].depart <= d.depart);
      FUZZ_CHECK(ids.insert(d.id).second);
      for (road::EdgeId e : d.route) FUZZ_CHECK(e.valid() && e.index() < net.edges.size());
      for (road::EdgeId e : d.via) FUZZ_CHECK(e.valid() && e.index() < net.edges.size());
      if (!d.is_trip()) FUZZ_CHECK(d.from == d.route.front() && d.to == d.route.back());
      for (road::EdgeId e : {d.from, d.to}) FUZZ_CHECK(!e.valid() || e.index() < net.edges.size());
    }
  });
  return 0;
}
