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
  std::vector<std::string> sumo_input;            // how SUMO is told: {"-c", cfg} or {"-n", net}
  // Whether the driver passes `routes` as --route-files: for a generated scenario, or where it
  // rewrote the demand; a configuration names its own.
  bool routes_on_command_line = false;
  // The configuration's time window: SUMO inserts no vehicle departing before `begin`; the groups
  // count the vehicles departing in [begin, end).
  double begin = 0, end = INFINITY;
};

// Splits SUMO's file list (comma-separated, blanks around the names ignored), each relative to
// `dir`.
inline std::vector<std::filesystem::path> file_list(const std::filesystem::path& dir,
                                                    const std::string& list) {
  std::vector<std::filesystem::path> files;
  std::stringstream in(list);
  for (std::string file; std::getline(in, file, ',');) {
    const auto first = file.find_first_not_of(" \t\n"), last = file.find_last_not_of(" \t\n");
    if (first != std::string::npos) files.push_back(dir / file.substr(first, last - first + 1));
  }
  return files;
}

// The value of option `name` in a SUMO configuration: SUMO reads options from any section
// (<input>, <time>, ...); empty if absent.
inline std::string config_value(const pugi::xml_node& root, const char* name) {
  for (const pugi::xml_node& section : root.children()) {
    if (const pugi::xml_node option = section.child(name)) {
      return option.attribute("value").as_string();
    }
  }
  return "";
}

// A time option in seconds (SUMO also writes "h:m:s"; both are read), `fallback` where absent.
inline double config_seconds(const std::filesystem::path& cfg, const pugi::xml_node& root,
                             const char* name, double fallback) {
  const std::string text = config_value(root, name);
  if (text.empty()) return fallback;
  double seconds = 0;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ':');) {
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(value)) {
      throw dynroute::ParseError(
          cfg.string(), 0, std::string("<") + name + " value=\"" + text + "\"> is not a time");
    }
    seconds = seconds * 60 + value;
  }
  return seconds;
}

// What dynroute-sumo needs of a SUMO configuration: the net (which it reads) and the time window;
// the route and additional files only in case --request or --demand-until rewrites the demand.
// Everything else SUMO reads itself from the configuration, which is passed on unchanged. Roots
// <configuration> and <sumoConfiguration> (SUMO accepts both); paths relative to the file.
inline Scenario read_sumocfg(const std::filesystem::path& cfg) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_file(cfg.c_str());
  if (!ok) {
    throw dynroute::ParseError(cfg.string(), 0,
                               std::string("not a SUMO configuration: ") + ok.description());
  }
  const pugi::xml_node root = doc.document_element();
  const std::string root_name = root.name();
  if (root_name != "configuration" && root_name != "sumoConfiguration") {
    throw dynroute::ParseError(cfg.string(), 0,
                               "not a SUMO configuration: the root element is <" + root_name +
                                   ">, not <configuration> or <sumoConfiguration>");
  }
  const std::string net = config_value(root, "net-file");
  if (net.empty()) throw dynroute::ParseError(cfg.string(), 0, "needs <net-file value=...>");
  Scenario s;
  const std::filesystem::path dir = cfg.parent_path();
  s.net = dir / net;
  s.routes = file_list(dir, config_value(root, "route-files"));
  s.additional = file_list(dir, config_value(root, "additional-files"));
  s.sumo_input = {"-c", cfg.string()};
  s.begin = config_seconds(cfg, root, "begin", 0.0);
  s.end = config_seconds(cfg, root, "end", INFINITY);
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
  s.sumo_input = {"-n", s.net.string()};
  s.routes_on_command_line = true;
  return s;
}

}  // namespace sumo_driver
