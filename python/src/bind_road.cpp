// dynroute.SumoNet: a SUMO .net.xml as a Graph whose nodes are the edges a vehicle class may use
// and whose arcs are the turns between them, with SUMO edge ids at the surface.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "dynroute/io/sumo_net.hpp"
#include "dynroute/road/edge_attributes.hpp"
#include "graph.hpp"

namespace dynroute::python {
namespace {

class SumoNet : public Graph {
 public:
  explicit SumoNet(std::shared_ptr<const Road> road)
      : Graph(road, to_numpy(road::free_flow_times(road->net, road->turns).vector())) {}

  const road::RoadNetwork& net() const { return road()->net; }
  const road::TurnGraph& turns() const { return road()->turns; }
};

std::shared_ptr<SumoNet> read_net(const std::string& path, const std::string& vclass) {
  const road::VehicleClasses classes = road::vehicle_class_bit(vclass);
  if (classes == 0) {
    throw InvalidArgument("read_sumo_net: vclass '" + vclass + "' is not a SUMO vehicle class");
  }
  auto road = std::make_shared<Road>();
  {
    py::gil_scoped_release release;
    road->net = io::read_sumo_net(path);
    road->turns = road::build_turn_graph(road->net, classes);
  }
  return std::make_shared<SumoNet>(std::move(road));
}

std::vector<std::string> edge_ids(const SumoNet& net) {
  std::vector<std::string> out;
  out.reserve(net.digraph().num_nodes());
  for (std::uint32_t v = 0; v < net.digraph().num_nodes(); ++v) {
    out.push_back(net.turns().sumo_id(net.net(), NodeId(v)));
  }
  return out;
}

py::object turn(const SumoNet& net, const py::handle& from, const py::handle& to) {
  const ArcId a = net.turns().turn(node_arg(net, from, "SumoNet.turn: from"),
                                   node_arg(net, to, "SumoNet.turn: to"));
  return a.valid() ? py::object(py::int_(a.value())) : py::object(py::none());
}

std::vector<std::string> route(const SumoNet& net, const std::vector<std::uint32_t>& nodes) {
  std::vector<NodeId> ids;
  for (const std::uint32_t v : nodes) ids.push_back(node_arg(net, py::int_(v), "SumoNet.route"));
  return net.turns().route(net.net(), ids);
}

std::string vclass_names(road::VehicleClasses classes) {
  std::string out;
  for (std::size_t i = 0; i < road::vehicle_class_names.size(); ++i) {
    if (((classes >> i) & 1U) == 0) continue;
    if (!out.empty()) out += ' ';
    out.append(road::vehicle_class_names[i]);
  }
  return out;
}

py::array_t<double> edge_lengths(const SumoNet& net) {
  std::vector<double> out;
  for (std::uint32_t v = 0; v < net.digraph().num_nodes(); ++v) {
    out.push_back(net.net().edge_length(net.turns().edge[NodeId(v)]));
  }
  return to_numpy(out);
}

std::string net_repr(const SumoNet& net) {
  return "<dynroute.SumoNet '" + net.net().source +
         "': " + std::to_string(net.digraph().num_nodes()) + " edges and " +
         std::to_string(net.digraph().num_arcs()) + " turns for " +
         vclass_names(net.turns().classes) + ">";
}

void bind_sumo_net_class(py::module_& m) {
  py::class_<SumoNet, Graph, std::shared_ptr<SumoNet>>(m, "SumoNet", R"doc(
A SUMO network as a Graph: node i is the edge `edges[i]` (the normal edges with a lane the
vehicle class may use), arcs are the turns SUMO allows between them, and the graph's weights are
free-flow seconds per turn (the internal lanes, then the next edge at its speed limit). Every
query object takes SUMO edge ids as sources and targets and gives each Path its `edges`, a route
SUMO accepts. Made by read_sumo_net.

>>> net = dynroute.read_sumo_net("tiny.net.xml")   # two edges, E0 then E1
>>> net.edges, net.node("E1"), net.turn("E0", "E1"), net.vclass
(['E0', 'E1'], 1, 0, 'passenger')
>>> p = dynroute.ShortestPaths(net).path("E0", "E1")
>>> p.edges, p.cost    # free-flow seconds after E0: 50 m at 10 m/s
(['E0', 'E1'], 5.0)
)doc")
      .def_property_readonly(
          "source", [](const SumoNet& n) { return n.net().source; }, "The file it was read from.")
      .def_property_readonly("edges", &edge_ids, "The SUMO edge id of every node, by node id.")
      .def_property_readonly(
          "vclass", [](const SumoNet& n) { return vclass_names(n.turns().classes); },
          "The vehicle class whose edges and turns the graph holds.")
      .def(
          "node",
          [](const SumoNet& n, const std::string& id) {
            return node_arg(n, py::str(id), "SumoNet.node").value();
          },
          py::arg("edge_id"),
          "The node id of a SUMO edge; UnknownId if the net lacks it, InvalidArgument if the "
          "vehicle class may not use it.")
      .def(
          "edge",
          [](const SumoNet& n, const py::handle& v) {
            return n.turns().sumo_id(n.net(), node_arg(n, v, "SumoNet.edge"));
          },
          py::arg("node"), "The SUMO edge id of a node.")
      .def("turn", &turn, py::arg("from_edge"), py::arg("to_edge"),
           "The arc id of the turn between two edges (ids or nodes), or None if SUMO has none.")
      .def("route", &route, py::arg("nodes"), "The SUMO edge ids of a sequence of node ids.")
      .def(
          "free_flow_times",
          [](const SumoNet& n) {
            return to_numpy(road::free_flow_times(n.net(), n.turns()).vector());
          },
          "Seconds per turn at the speed limits (the graph's own weights), by arc id.")
      .def(
          "turn_lengths",
          [](const SumoNet& n) {
            return to_numpy(road::turn_lengths(n.net(), n.turns()).vector());
          },
          "Metres per turn (internal lanes plus the next edge), by arc id.")
      .def("edge_lengths", &edge_lengths, "Metres per edge, by node id.")
      .def("__repr__", &net_repr);
}

}  // namespace

void bind_road(py::module_& m) {
  bind_sumo_net_class(m);
  m.def("read_sumo_net", &read_net, py::arg("path"), py::arg("vclass") = "passenger", R"doc(
Reads a SUMO .net.xml (or .net.xml.gz) into a SumoNet for the vehicle class (a SUMO vClass name,
default "passenger"). Raises ParseError (with source and line) for a malformed file, InvalidArgument
for an unknown class.

>>> dynroute.read_sumo_net("tiny.net.xml", vclass="bus")
<dynroute.SumoNet 'tiny.net.xml': 2 edges and 1 turns for bus>
)doc");
}

}  // namespace dynroute::python
