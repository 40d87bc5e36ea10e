// Where a dynroute-sumo run's network and demand come from: a .sumocfg file, or the built-in
// Manhattan scenario generated with SUMO's own tools (no data files).
#pragma once

#include <pugixml.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"

namespace sumo_driver {

struct Scenario {
  std::filesystem::path net;
  std::vector<std::filesystem::path> routes;
  std::vector<std::filesystem::path> additional;  // SUMO loads them first (vTypes, routes)
  std::vector<std::string> sumo_input;  // how SUMO is told: {"-c", cfg} or {"-n", net}; the
                                        // driver adds --route-files
  // The configuration's time window: SUMO inserts no vehicle departing before `begin`; the groups
  // count the vehicles departing in [begin, end).
  double begin = 0, end = INFINITY;
};

// Splits SUMO's comma-separated file list, each relative to `dir`.
inline std::vector<std::filesystem::path> file_list(const std::filesystem::path& dir,
                                                    const std::string& list) {
  std::vector<std::filesystem::path> files;
  std::stringstream in(list);
  for (std::string file; std::getline(in, file, ',');) {
    if (!file.empty()) files.push_back(dir / file);
  }
  return files;
}

// The net-file, route-files and additional-files of a SUMO configuration (paths relative to it).
inline Scenario read_sumocfg(const std::filesystem::path& cfg) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_file(cfg.c_str());
  if (!ok) {
    throw dynroute::ParseError(cfg.string(), 0,
                               std::string("not a SUMO configuration: ") + ok.description());
  }
  const pugi::xml_node input = doc.child("configuration").child("input");
  const std::string net = input.child("net-file").attribute("value").as_string();
  const std::string routes = input.child("route-files").attribute("value").as_string();
  if (net.empty() || routes.empty()) {
    throw dynroute::ParseError(
        cfg.string(), 0, "needs <input> with <net-file value=...> and <route-files value=...>");
  }
  Scenario s;
  const std::filesystem::path dir = cfg.parent_path();
  s.net = dir / net;
  s.routes = file_list(dir, routes);
  s.additional = file_list(dir, input.child("additional-files").attribute("value").as_string());
  s.sumo_input = {"-c", cfg.string()};
  const pugi::xml_node time = doc.child("configuration").child("time");
  s.begin = time.child("begin").attribute("value").as_double(0);
  s.end = time.child("end").attribute("value").as_double(INFINITY);
  return s;
}

// Runs a command; throws with its text if it fails.
inline void run_tool(const std::string& command) {
  if (std::system(command.c_str()) != 0) {
    throw dynroute::Error("dynroute-sumo: this command failed: " + command);
  }
}

// The paper's Manhattan grid, generated in `dir`: 5 x 4 junctions 300 m by 200 m apart, two lanes
// each way, traffic lights guessed; 150 random trips, one per second, drawn with `seed`
// (../shared/notes/SUMO.md's recipe).
inline Scenario generate_manhattan(const std::filesystem::path& dir, std::uint64_t seed) {
  std::filesystem::create_directories(dir);
  const std::string sumo_home = std::getenv("SUMO_HOME") ? std::getenv("SUMO_HOME") : "";
  if (sumo_home.empty()) {
    throw dynroute::Error(
        "dynroute-sumo: set SUMO_HOME (Debian: export SUMO_HOME=/usr/share/sumo)");
  }
  Scenario s;
  s.net = dir / "manhattan.net.xml";
  s.routes = {dir / "manhattan.trips.xml"};
  const std::string quiet = " > \"" + (dir / "generate.log").string() + "\" 2>&1";
  run_tool(
      "netgenerate --grid --grid.x-number 5 --grid.y-number 4 --grid.x-length 300"
      " --grid.y-length 200 -L 2 --tls.guess --seed " +
      std::to_string(seed) + " -o \"" + s.net.string() + "\"" + quiet);
  run_tool("python3 \"" + sumo_home + "/tools/randomTrips.py\" -n \"" + s.net.string() +
           "\" -e 150 -p 1 --seed " + std::to_string(seed) + " -o \"" + s.routes[0].string() +
           "\"" + quiet);
  s.sumo_input = {"-n", s.net.string()};  // the route files follow as --route-files
  return s;
}

}  // namespace sumo_driver
