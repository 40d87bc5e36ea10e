// TimeDependentDijkstra: earliest arrival when an arc's duration depends on when it is entered
// (a signal's wait for green, a forecast that changes over the horizon), as a reusable query.
//
// Contract
//   run(duration, s, t, depart): leaving s at time `depart`, the earliest time t can be reached,
//   where entering arc a at time x takes duration(a, x) seconds (an ArcDurations metric). A node's
//   label is the time the search reaches it; a path's arrival is its arcs' durations applied in
//   turn from `depart` (no waiting at nodes beyond what the durations say).
//   Exact when every arc is FIFO: x + duration(a, x) is non-decreasing in x (arriving later never
//   gets one out earlier; a wait for the next green is FIFO). Then the search is Dijkstra's on
//   arrival times and the earliest arrival needs only loopless paths. Where an arc is not FIFO
//   the path returned (without a bound, or with a consistent one) is a real path with the
//   arrival it reports, though maybe not the earliest.
//   Goal direction: run(..., bound) takes bound(v, x), a lower bound on the time from v, reached
//   at x, to t (0 at t). Nodes are taken in order of x + bound(v, x), and a node whose label
//   improves after it was taken is taken again, so any admissible bound (never above the true
//   remaining time) keeps the answer exact under FIFO; it may depend on x (e.g. exact static
//   distances once x is past the part of the horizon where durations vary). Default: 0.
//   Same filters, tie rule (equal keys are taken in increasing node id) and O(touched) reset as
//   Dijkstra; the query object is bound to the topology and the metric is passed per query.
//   Checked (InvalidArgument): ids in range; `depart` finite; every duration read >= 0 and not
//   NaN (naming the arc, the entry time and the value). A duration of +infinity makes the arc
//   unusable at that time. Complexity: O((m' + n') log n') for the n' nodes and m' arcs touched,
//   one duration call per relaxed arc; no allocation after the first query.
//   Reference: S. E. Dreyfus, "An appraisal of some shortest-path algorithms", 1969 (the
//   label-setting rule on arrival times); K. L. Cooke, E. Halsey, 1966; FIFO exactness:
//   A. Orda, R. Rom, "Shortest-path and minimum-delay algorithms in networks with time-dependent
//   edge-length", 1990.
#pragma once

#include <cmath>
#include <concepts>
#include <optional>
#include <type_traits>

#include "dynroute/core/format.hpp"
#include "dynroute/graph/concepts.hpp"
#include "dynroute/search/detail/search_core.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute {

// A time-dependent metric: duration(arc, entry time) in seconds.
template <class D>
concept ArcDurations = std::invocable<const D&, ArcId, double> &&
    std::is_arithmetic_v<std::remove_cvref_t<std::invoke_result_t<const D&, ArcId, double>>>;

// A lower bound on the time left to the target from a node reached at a given time.
template <class B>
concept TimeBound = std::invocable<const B&, NodeId, double> &&
    std::is_arithmetic_v<std::remove_cvref_t<std::invoke_result_t<const B&, NodeId, double>>>;

// No goal direction.
struct NoTimeBound {
  constexpr double operator()(NodeId, double) const noexcept { return 0; }
};

template <Digraph G>
class TimeDependentDijkstra {
 public:
  // Allocates the scratch arrays once, here, so queries never allocate them.
  explicit TimeDependentDijkstra(const G& g) : g_(&g) {
    labels_.prepare(g.num_nodes());
    heap_.reserve(g.num_nodes());
  }

  // Searches from s (left at `depart`) until t is settled; returns whether t is reachable.
  template <ArcDurations D, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll,
            TimeBound B = NoTimeBound>
  bool run(const D& duration, NodeId s, NodeId t, double depart, const AF& arc_ok = {},
           const NF& node_ok = {}, const B& bound = {}) {
    target_ = NodeId::invalid();
    detail::check_node(s, g_->num_nodes(), "source");
    detail::check_node(t, g_->num_nodes(), "target");
    if (!std::isfinite(depart)) {
      throw InvalidArgument("departure time " + detail::number_to_string(depart) +
                            " is not finite");
    }
    detail::begin_search(*g_, labels_, heap_);
    labels_.set(s, depart, ArcId::invalid());
    heap_.push(depart, s);
    const auto key = [&](NodeId v, double at) {
      if constexpr (std::is_same_v<B, NoTimeBound>) {
        return at;
      } else {
        return v == t ? at : at + static_cast<double>(bound(v, at));
      }
    };
    while (!heap_.empty()) {
      const auto [popped, u] = heap_.pop();
      const double at = labels_.dist(u);
      if (popped > key(u, at)) continue;  // stale entry
      if (u == t) {
        target_ = t;
        return true;
      }
      relax(duration, u, at, arc_ok, node_ok, key);
    }
    return false;
  }

  // The earliest path to t, its cost the travel time (arrival - depart), or nullopt.
  template <ArcDurations D, ArcFilter AF = AllowAll, NodeFilter NF = AllowAll>
  std::optional<Path<double>> earliest_path(const D& duration, NodeId s, NodeId t, double depart,
                                            const AF& arc_ok = {}, const NF& node_ok = {}) {
    if (!run(duration, s, t, depart, arc_ok, node_ok)) return std::nullopt;
    return path();
  }

  // The last run's target (invalid if unreached), its arrival time and the path to it (cost:
  // the travel time).
  NodeId target() const noexcept { return target_; }
  double arrival() const noexcept {
    return target_.valid() ? labels_.dist(target_) : detail::infinity<double>();
  }
  Path<double> path() const {
    if (!target_.valid()) throw InvalidArgument("the last search reached no target");
    Path<double> p;
    detail::extract_path(*g_, labels_, target_, p);
    p.cost = labels_.dist(target_) - departure();
    return p;
  }
  // Nodes whose labels the last query set, in the order they were first reached.
  const std::vector<NodeId>& touched_nodes() const noexcept { return labels_.touched(); }

 private:
  double departure() const noexcept { return labels_.dist(labels_.touched().front()); }

  template <class D, class AF, class NF, class Key>
  void relax(const D& duration, NodeId u, double at, const AF& arc_ok, const NF& node_ok,
             const Key& key) {
    for (ArcId a : g_->out_arcs(u)) {
      if (!arc_ok(a)) continue;
      const NodeId v = g_->head(a);
      if (!node_ok(v)) continue;
      const double took = static_cast<double>(duration(a, at));
      if (!(took >= 0)) {
        throw InvalidArgument("arc " + to_string(a) + " entered at " +
                              detail::number_to_string(at) + " has duration " +
                              detail::number_to_string(took) +
                              "; durations must be >= 0 and not NaN");
      }
      const double reach = at + took;
      if (reach < labels_.dist(v)) {
        labels_.set(v, reach, a);
        heap_.push(key(v, reach), v);
      }
    }
  }

  const G* g_;
  detail::Labels<double> labels_;
  detail::LazyHeap<double> heap_;
  NodeId target_ = NodeId::invalid();
};

}  // namespace dynroute
