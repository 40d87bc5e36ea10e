// Goal-directed lower bounds on a turn graph, for AStar.
//
// Contract
//   StraightLineHeuristic(net, tg, w): h(v) = r * |p(v) - p(t)|, where p(v) is the position of the
//   junction at the end of v's edge and r = min over arcs (e -> f) of w(e -> f) / |p(e) - p(f)|
//   (arcs that do not move are skipped). For travel times r is the inverse of the fastest speed
//   the net's geometry allows (close to 1 / max speed where lane lengths follow the drawing); for
//   lengths it is the smallest length-to-displacement ratio. Because every arc costs at least r
//   times its straight-line displacement, h is consistent for any target (triangle inequality), so
//   AStar stays exact even on nets whose lane lengths were edited away from their geometry.
//   Construction O(m); evaluation O(1).
#pragma once

#include <cmath>
#include <limits>

#include "dynroute/graph/concepts.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"

namespace dynroute::road {

class StraightLineHeuristic {
 public:
  template <ArcWeights W>
  StraightLineHeuristic(const RoadNetwork& net, const TurnGraph& tg, const W& w) {
    x_.resize(tg.graph.num_nodes());
    y_.resize(tg.graph.num_nodes());
    for (std::uint32_t i = 0; i < tg.graph.num_nodes(); ++i) {
      const Junction& j = net.junctions[net.edges[tg.edge[NodeId(i)]].to];
      x_[i] = j.x;
      y_[i] = j.y;
    }
    double ratio = std::numeric_limits<double>::infinity();
    for (std::uint32_t i = 0; i < tg.graph.num_arcs(); ++i) {
      const ArcId a(i);
      const double d = distance(tg.graph.tail(a), tg.graph.head(a));
      if (d > 0) ratio = std::min(ratio, static_cast<double>(w(a)) / d);
    }
    // A hair below the bound, so rounding in hypot cannot make h inconsistent.
    ratio_ = std::isfinite(ratio) ? ratio * (1 - 1e-9) : 0.0;
  }

  // Units of cost per metre of straight-line distance (the r above).
  double ratio() const noexcept { return ratio_; }

  // The potential for one target, for AStar::shortest_path.
  auto to(NodeId target) const {
    return [this, target](NodeId v) { return ratio_ * distance(v, target); };
  }

 private:
  double distance(NodeId a, NodeId b) const noexcept {
    return std::hypot(x_[a.index()] - x_[b.index()], y_[a.index()] - y_[b.index()]);
  }
  std::vector<double> x_, y_;
  double ratio_ = 0;
};

}  // namespace dynroute::road
