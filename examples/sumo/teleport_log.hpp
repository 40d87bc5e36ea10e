// Why SUMO teleported each vehicle, read from the warnings it writes with --error-log. TraCI says
// which vehicles start teleporting in a step but not why; the warning line does (SUMO 1.15):
//
//   Warning: Teleporting vehicle 'v7'; waited too long (jam), lane='e_0', time=120.00.
//   Warning: Teleporting vehicle 'v7'; waited too long (jam, highway), lane='e_0', time=120.00.
//   Warning: Teleporting vehicle 'v8'; waited too long (wrong lane), lane='e_1', time=130.00.
//   Warning: Teleporting vehicle 'v9'; junction collision with vehicle 'v3', lane=':j_0_0', ...
//   Warning: Teleporting vehicle 'v9' after earlier collision, lane='e_0', time=140.00.
//
// Causes: "jam" (no room ahead), "yield" (no gap to enter), "wrong_lane" (no lane change to a
// lane that continues its route), "collision" (SUMO's --collision.action teleport) and "other"
// for a reason this reader does not know; the reason is read before the line's lane. Lines that
// are no teleport are skipped: the file also holds every other warning and error of the run.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <fstream>
#include <string>
#include <string_view>
#include <unordered_map>

namespace sumo_driver {

inline constexpr std::array<const char*, 5> teleport_cause_names = {"jam", "yield", "wrong_lane",
                                                                    "collision", "other"};
using TeleportCounts = std::array<long, teleport_cause_names.size()>;  // by teleport_cause_names

namespace detail {

inline std::size_t teleport_cause(std::string_view reason) {
  reason = reason.substr(0, reason.find(", lane="));
  if (reason.find("(jam") != std::string_view::npos) return 0;
  if (reason.find("(yield") != std::string_view::npos) return 1;
  if (reason.find("(wrong lane") != std::string_view::npos) return 2;
  if (reason.find("collision") != std::string_view::npos) return 3;
  return 4;
}

}  // namespace detail

// Adds one teleport to `by_vehicle` if `line` is SUMO's teleport warning; else leaves it alone.
inline void count_teleport(std::string_view line,
                           std::unordered_map<std::string, TeleportCounts>& by_vehicle) {
  constexpr std::string_view prefix = "Warning: Teleporting vehicle '";
  if (line.substr(0, prefix.size()) != prefix) return;
  const std::string_view rest = line.substr(prefix.size());
  // The id ends at "';" (a reason follows) or at "' after earlier collision".
  const std::size_t end = std::min(rest.find("';"), rest.find("' after "));
  if (end == std::string_view::npos) return;
  TeleportCounts& counts = by_vehicle[std::string(rest.substr(0, end))];
  ++counts[detail::teleport_cause(rest.substr(end + 1))];
}

// The teleports in SUMO's error log at `path`, by vehicle id; empty when there is no such file
// (a run that stopped before SUMO started).
inline std::unordered_map<std::string, TeleportCounts> read_teleport_log(const std::string& path) {
  std::unordered_map<std::string, TeleportCounts> by_vehicle;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) count_teleport(line, by_vehicle);
  return by_vehicle;
}

}  // namespace sumo_driver
