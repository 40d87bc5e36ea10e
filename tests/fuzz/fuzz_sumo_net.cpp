// SUMO .net.xml, plain or gzip (or, when the input starts with the byte 0x00, a net written from
// the bytes by net_generator.hpp), then what every user of a net does next: the turn graph, its
// weights, the signal plans and one search. A net that parses must give finite, non-negative turn
// weights, signal waits that are non-negative (or infinite for a link that never passes), and a
// search that terminates with a valid path.
#include <cmath>
#include <cstdint>
#include <string>

#include "dynroute/io/file.hpp"
#include "dynroute/io/sumo_net.hpp"
#include "dynroute/road/turn_graph.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "fuzz/fuzz_support.hpp"
#include "fuzz/net_generator.hpp"

using namespace dynroute;

namespace {

void check_signals(const road::RoadNetwork& net) {
  for (const road::TrafficLight& tl : net.traffic_lights) {
    for (std::size_t link = 0; link < tl.green.size(); ++link) {
      FUZZ_CHECK(tl.green[link] >= 0 && tl.green[link] <= tl.cycle);
      for (double t : {0.0, 17.5, 3600.0}) {
        const double wait = tl.wait_for_green(link, t);
        FUZZ_CHECK(wait >= 0);  // NaN fails too
        FUZZ_CHECK(std::isinf(wait) || wait <= tl.cycle);
        (void)tl.green_at(link, t);
      }
    }
  }
}

void check_turn_graph(const road::RoadNetwork& net) {
  const road::TurnGraph tg = road::build_turn_graph(net);
  const ArcArray<double> time = road::free_flow_times(net, tg);
  const ArcArray<double> length = road::turn_lengths(net, tg);
  for (std::uint32_t a = 0; a < tg.graph.num_arcs(); ++a) {
    FUZZ_CHECK(std::isfinite(time[ArcId(a)]) && time[ArcId(a)] >= 0);
    FUZZ_CHECK(std::isfinite(length[ArcId(a)]) && length[ArcId(a)] >= 0);
  }
  if (tg.graph.num_nodes() == 0) return;
  const NodeId s(0), t(static_cast<std::uint32_t>(tg.graph.num_nodes() - 1));
  Dijkstra<StaticDigraph, double> search(tg.graph);
  if (!search.run(time, s, t)) return;
  const auto path = search.path();
  FUZZ_CHECK(path.nodes.front() == s && path.nodes.back() == t);
  double sum = 0;
  for (ArcId a : path.arcs) sum += time[a];
  FUZZ_CHECK(std::abs(sum - path.cost) <= 1e-9 * (1 + sum));
  // The route as SUMO edge ids names edges the net has.
  for (const std::string& id : tg.route(net, {path.nodes.begin(), path.nodes.end()})) {
    FUZZ_CHECK(net.edge(id).valid());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size > 0 && data[0] == 0) {
    fuzz::Bytes in(data + 1, size - 1);
    bytes = fuzz::generated_net(in);
  }
  fuzz::accepts([&] {
    const road::RoadNetwork net =
        io::parse_sumo_net(io::gunzip_if_compressed(bytes, "fuzz.net.xml"), "fuzz.net.xml");
    check_signals(net);
    check_turn_graph(net);
  });
  return 0;
}
