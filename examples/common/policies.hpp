// The policies the drivers navigate with, by name: one list for every driver's --policy, one
// dispatch from a name to a policy object. The language model's policy needs a server and is
// added by the driver that has one (dynroute-sumo).
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "dynroute/decision/policy.hpp"

namespace driver_kit {

// The navigated policies that need nothing but the library, as --policy spells them.
inline constexpr std::array<std::string_view, 3> library_policies = {
    dynroute::decision::ArgminPolicy::name(), dynroute::decision::RuleBasedPolicy::name(),
    dynroute::decision::BayesianPolicy::name()};

inline bool is_library_policy(std::string_view name) {
  for (std::string_view p : library_policies) {
    if (p == name) return true;
  }
  return false;
}

// Calls run(policy) with the library policy of that name; false if there is none.
template <class Run>
bool with_library_policy(std::string_view name, const Run& run) {
  using namespace dynroute::decision;
  if (name == ArgminPolicy::name()) {
    ArgminPolicy policy;
    run(policy);
  } else if (name == RuleBasedPolicy::name()) {
    RuleBasedPolicy policy;
    run(policy);
  } else if (name == BayesianPolicy::name()) {
    BayesianPolicy policy;
    run(policy);
  } else {
    return false;
  }
  return true;
}

// "a, b or c" for help texts: `before` first, then the library policies, then `after`.
inline std::string policy_list(std::string_view before, std::string_view after) {
  std::string text(before);
  for (std::string_view p : library_policies) text += ", " + std::string(p);
  return text + " or " + std::string(after);
}

}  // namespace driver_kit
