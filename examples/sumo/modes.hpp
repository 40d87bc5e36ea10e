// dynroute-sumo's modes, as --policy names them: SUMO's own routes, SUMO's rerouting device, the
// library's policies and a language model's.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/policies.hpp"

namespace sumo_driver {

// What --policy takes: SUMO's own routes, SUMO's device, the library's policies, a language model.
inline std::vector<std::string> run_policies() {
  std::vector<std::string> names = {"static", "sumo-rerouting"};
  for (std::string_view p : driver_kit::library_policies) names.emplace_back(p);
  names.emplace_back("llm");
  return names;
}

// Whether the navigator runs (it reads SUMO's edges): the library's policies, the model's, and a
// Python policy of the Python binding ("python:NAME").
inline bool navigated(const std::string& policy) {
  return driver_kit::is_library_policy(policy) || policy == "llm" ||
         policy.rfind("python:", 0) == 0;
}

}  // namespace sumo_driver
