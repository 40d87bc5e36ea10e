// Path: the result of a single-pair search, returned by value.
#pragma once

#include <vector>

#include "dynroute/core/ids.hpp"

namespace dynroute {

template <class Dist>
struct Path {
  std::vector<NodeId> nodes;  // source first, target last; nodes.size() == arcs.size() + 1
  std::vector<ArcId> arcs;
  Dist cost{};

  friend bool operator==(const Path&, const Path&) = default;
};

}  // namespace dynroute
