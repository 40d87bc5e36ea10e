// dynroute-sumo compare DIR...: the runs' metrics side by side, a bar chart drawn by chart.py
// (matplotlib, run as a process on the metrics files), and three decisions' rationales; with
// --map FILE, edge_map.py's map of where the last run spent more or less time than the first.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"

#ifndef DYNROUTE_SUMO_CHART_SCRIPT
#define DYNROUTE_SUMO_CHART_SCRIPT "chart.py"
#endif
#ifndef DYNROUTE_SUMO_MAP_SCRIPT
#define DYNROUTE_SUMO_MAP_SCRIPT "edge_map.py"
#endif

namespace sumo_driver {

struct Run {
  std::string dir, mode;
  nlohmann::json metrics;
};

inline Run read_run(const std::string& dir) {
  const std::filesystem::path file = std::filesystem::path(dir) / "metrics.json";
  std::ifstream in(file);
  if (!in) throw dynroute::Error("dynroute-sumo compare: cannot read " + file.string());
  Run r{dir, "", nlohmann::json::parse(in, nullptr, false)};
  if (r.metrics.is_discarded() || !r.metrics.contains("groups")) {
    throw dynroute::ParseError(file.string(), 0, "not a dynroute-sumo metrics.json");
  }
  r.mode = r.metrics.value("policy", "?");
  if (r.metrics.value("coordination", "off") == "on") r.mode += "+coord";
  return r;
}

inline void print_side_by_side(const std::vector<Run>& runs) {
  const char* metrics[][2] = {{"travel_time", "travel time s"}, {"duration", "duration s"},
                              {"waiting_time", "waiting s"},    {"time_loss", "time loss s"},
                              {"route_length", "route m"},      {"arrived", "arrived"}};
  std::printf("%-13s %-14s", "group", "metric");
  for (const Run& r : runs) std::printf(" %15s", r.mode.c_str());
  std::printf("\n");
  for (const char* group : {"all", "controlled", "uncontrolled"}) {
    for (const auto& m : metrics) {
      std::printf("%-13s %-14s", group, m[1]);
      for (const Run& r : runs) {
        const auto& g = r.metrics["groups"][group];
        const double value = g.value(m[0], 0.0);
        std::printf(std::string(m[0]) == "arrived" ? " %15.0f" : " %15.1f", value);
      }
      std::printf("\n");
    }
  }
}

// Three rationales from the first run that made decisions: the first decision that did not take
// the first (shortest now) candidate, and the first two others.
inline void print_rationales(const std::vector<Run>& runs) {
  for (const Run& r : runs) {
    std::ifstream in(std::filesystem::path(r.dir) / "decisions.jsonl");
    std::vector<nlohmann::json> picked, others;
    for (std::string line; std::getline(in, line) && picked.size() < 1;) {
      const auto d = nlohmann::json::parse(line, nullptr, false);
      if (d.is_discarded()) continue;
      (d.value("chosen", 0) != 0 ? picked : others).push_back(d);
    }
    for (std::size_t i = 0; i < others.size() && picked.size() < 3; ++i)
      picked.push_back(others[i]);
    if (picked.empty()) continue;
    std::printf("\nWhy (%s, three decisions):\n", r.mode.c_str());
    for (const auto& d : picked) {
      std::printf("- %s at %.0f s on %s: %s\n", d.value("vehicle", "").c_str(),
                  d.value("time", 0.0), d.value("edge", "").c_str(),
                  d.value("rationale", "").c_str());
    }
    return;
  }
}

// The Python with Debian's matplotlib: $DYNROUTE_PYTHON, else /usr/bin/python3 (a python3 earlier
// on PATH, e.g. pyenv's, may lack it), else python3.
inline std::string python() {
  if (const char* chosen = std::getenv("DYNROUTE_PYTHON"); chosen != nullptr && *chosen != 0) {
    return chosen;
  }
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

inline void draw_chart(const std::vector<std::string>& dirs, std::string chart) {
  if (chart.empty())
    chart = (std::filesystem::path(dirs[0]).parent_path() / "comparison.png").string();
  std::string command = python() + " \"" DYNROUTE_SUMO_CHART_SCRIPT "\" --out \"" + chart + "\"";
  for (const auto& dir : dirs) command += " \"" + dir + "\"";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "dynroute-sumo compare: the chart failed (%s)\n", command.c_str());
  } else {
    std::printf("\nchart: %s\n", chart.c_str());
  }
}

// The edge map of the last run against the first (edge_map.py prints its table and says what
// failed); false if it failed.
inline bool draw_map(const std::vector<std::string>& dirs, const std::string& map) {
  std::printf("\n");
  std::fflush(stdout);  // (the script's lines come after the table)
  const std::string command = python() + " \"" DYNROUTE_SUMO_MAP_SCRIPT "\" --out \"" + map +
                              "\" \"" + dirs.front() + "\" \"" + dirs.back() + "\"";
  return std::system(command.c_str()) == 0;
}

// Exit status 0, or 2 when the map was asked for and could not be drawn.
inline int compare_runs(const std::vector<std::string>& dirs, const std::string& chart,
                        const std::string& map = "") {
  if (!map.empty() && dirs.size() < 2) {
    throw dynroute::InvalidArgument("dynroute-sumo compare --map needs two runs or more, got " +
                                    std::to_string(dirs.size()));
  }
  std::vector<Run> runs;
  for (const auto& dir : dirs) runs.push_back(read_run(dir));
  print_side_by_side(runs);
  draw_chart(dirs, chart);
  const bool mapped = map.empty() || draw_map(dirs, map);
  print_rationales(runs);
  return mapped ? 0 : 2;
}

}  // namespace sumo_driver
