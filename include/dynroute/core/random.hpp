// SplitMix64 (Steele, Lea, Flood 2014): the one mixing function behind every seeded draw and
// generated weight in dynroute, so that anyone can rebuild the same numbers.
#pragma once

#include <cstdint>

namespace dynroute::detail {

// The SplitMix64 finaliser: a bijection on 64 bits whose outputs look independent.
constexpr std::uint64_t splitmix64_finalizer(std::uint64_t x) noexcept {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

inline constexpr std::uint64_t splitmix64_gamma = 0x9E3779B97F4A7C15ULL;

// One SplitMix64 step from state x: the finaliser of x + gamma.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  return splitmix64_finalizer(x + splitmix64_gamma);
}

}  // namespace dynroute::detail
