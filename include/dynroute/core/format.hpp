// Numbers in messages: one spelling for every exception and log line that names a value.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>

namespace dynroute::detail {

// std::to_string, but NaN reads "NaN" (not "nan" or "-nan").
template <class T>
std::string number_to_string(T value) {
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(value)) return "NaN";
  }
  return std::to_string(value);
}

}  // namespace dynroute::detail
