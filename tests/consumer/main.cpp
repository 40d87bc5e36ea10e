// A consumer of dynroute: shortest path on a generated grid, and the SUMO reader on a tiny net.
#include <dynroute/dynroute.hpp>
#include <dynroute/io/sumo_net.hpp>

#include <iostream>

#if defined(CONSUMER_LLM)
#include <dynroute/llm/openai_backend.hpp>
#include <dynroute/llm/policy.hpp>

// The llm component links: its backend builds a request body, and no server is needed for that.
bool llm_component_works() {
  dynroute::llm::OpenAiBackend backend({.base_url = "http://127.0.0.1:9/v1"});
  dynroute::llm::LlmPolicy policy(backend);
  const auto body = backend.body({"system", "user", 3, 240});
  return body["response_format"]["type"] == "json_schema" && policy.stats().decisions == 0;
}
#else
bool llm_component_works() { return true; }
#endif

int main() {
  const auto grid = dynroute::io::make_grid(30, 30);
  dynroute::Dijkstra<dynroute::StaticDigraph, std::int64_t> search(grid.graph);
  const auto path = search.shortest_path(grid.weight, dynroute::NodeId(0), dynroute::NodeId(899));
  if (!path) return 1;
  const auto net = dynroute::io::parse_sumo_net(
      "<net><junction id='a' x='0' y='0'/><junction id='b' x='9' y='0'/>"
      "<edge id='e' from='a' to='b'><lane id='e_0' index='0' speed='10' length='9'/></edge></net>",
      "inline");
  std::cout << "dynroute " << dynroute::version_major << "." << dynroute::version_minor
            << ": grid cost " << path->cost << ", " << net.edges.size() << " SUMO edge\n";
  return net.edges.size() == 1 && llm_component_works() ? 0 : 1;
}
