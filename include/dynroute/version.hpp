// dynroute: the single source of the library version (CMake reads these lines).
#pragma once

#define DYNROUTE_VERSION_MAJOR 0
#define DYNROUTE_VERSION_MINOR 1
#define DYNROUTE_VERSION_PATCH 0

namespace dynroute {
inline constexpr int version_major = DYNROUTE_VERSION_MAJOR;
inline constexpr int version_minor = DYNROUTE_VERSION_MINOR;
inline constexpr int version_patch = DYNROUTE_VERSION_PATCH;
}  // namespace dynroute
