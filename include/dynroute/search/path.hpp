// Path and PathView: the result of a single-pair search, and a view of one that a query object
// keeps in its own memory (valid until that object's next query), so repeated queries need not
// allocate. Endpoint: one end of an edge-to-segment query.
#pragma once

#include <span>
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

template <class Dist>
struct PathView {
  std::span<const NodeId> nodes;  // as in Path
  std::span<const ArcId> arcs;
  Dist cost{};

  Path<Dist> to_path() const {
    return {{nodes.begin(), nodes.end()}, {arcs.begin(), arcs.end()}, cost};
  }
};

// A source or target of a query from several sources to any of several targets. For a source,
// `offset` is the cost already spent before the node (a vehicle part-way along its edge: the rest
// of that edge); for a target, the cost still to come after it (e.g. the rest of a plan from
// there). Offsets are >= 0 and finite; a query checks them and throws InvalidArgument otherwise.
template <class Dist>
struct Endpoint {
  NodeId node;
  Dist offset{};
};

}  // namespace dynroute
