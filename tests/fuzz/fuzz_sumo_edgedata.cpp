// The edgeData reader of dynroute-predict against a small net: intervals ordered and disjoint,
// every record on a net edge at most once per interval, every number finite and in range.
#include <cmath>
#include <cstdint>
#include <set>
#include <string>

#include "dynroute/io/sumo_edgedata.hpp"
#include "fuzz/fuzz_support.hpp"
#include "fuzz/net_fixture.hpp"

using namespace dynroute;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const road::RoadNetwork& net = fuzz::fixture_net();
  fuzz::accepts([&] {
    const io::EdgeDataSeries series = io::parse_sumo_edgedata(text, "fuzz.edgedata.xml", net);
    double previous_end = -INFINITY;
    for (const io::EdgeDataInterval& interval : series.intervals) {
      FUZZ_CHECK(std::isfinite(interval.begin) && interval.begin < interval.end);
      FUZZ_CHECK(interval.begin >= previous_end);
      previous_end = interval.end;
      std::set<std::uint32_t> seen;
      for (const io::EdgeDataRecord& r : interval.edges) {
        FUZZ_CHECK(r.edge.valid() && r.edge.index() < net.edges.size());
        FUZZ_CHECK(seen.insert(r.edge.value()).second);
        for (double v : {r.travel_time, r.speed}) FUZZ_CHECK(std::isfinite(v) && v >= -1);
        for (double v : {r.density, r.waiting_time, r.sampled_seconds}) {
          FUZZ_CHECK(std::isfinite(v) && v >= 0);
        }
      }
    }
  });
  return 0;
}
