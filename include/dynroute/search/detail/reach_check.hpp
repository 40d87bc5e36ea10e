// ReachCheck<G>: whether t can be reached from s through the arcs and nodes filters allow, by a
// depth-first search from both ends at once. ESX asks this before every search (ksp/detail/
// alternatives_engine.hpp): a batch of exclusions that cuts s from t is put back rather than
// searched, and a cut found from s alone scans all that s still reaches.
//
// Contract
//   reaches(g, s, t, arc_ok, node_ok, first_arc): true iff some path s -> t uses only arcs a with
//   arc_ok(a) and, after s, only nodes v with node_ok(v) (t included); s == t is reachable. The two
//   sides expand a node each in turn: the forward side takes first_arc(x) first where that is a
//   valid arc out of x (e.g. the next arc of a shortest-path tree to t), the backward side the in
//   arcs in order. A cut shows once the smaller side has run out, a path once the sides meet.
//   Scratch (marks by node, two stacks) is kept between calls and reset in O(1) by a stamp;
//   g may change size between calls.
//   Complexity: O(the nodes and arcs the two sides see), at most twice the smaller side's
//   reachable part when s and t are cut apart.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "dynroute/core/ids.hpp"

namespace dynroute::detail {

template <class G>
class ReachCheck {
 public:
  template <class AF, class NF, class FirstArc>
  bool reaches(const G& g, NodeId s, NodeId t, const AF& arc_ok, const NF& node_ok,
               const FirstArc& first_arc) {
    if (s == t) return true;
    if (!node_ok(t)) return false;
    begin(g.num_nodes());
    forward_.assign(1, s);
    backward_.assign(1, t);
    mark_[s.index()] = ahead_;
    mark_[t.index()] = behind_;
    while (!forward_.empty() && !backward_.empty()) {
      if (step_forward(g, arc_ok, node_ok, first_arc) || step_backward(g, arc_ok, node_ok)) {
        return true;
      }
    }
    return false;
  }

 private:
  void begin(std::size_t n) {
    if (mark_.size() < n) mark_.resize(n, 0);
    if (ahead_ >= std::numeric_limits<std::uint32_t>::max() - 2) {  // the stamps would wrap
      std::fill(mark_.begin(), mark_.end(), 0);
      ahead_ = 0;
    }
    ahead_ += 2;
    behind_ = ahead_ + 1;
  }

  // One node off the forward stack, its unseen heads onto it; true where one is marked behind.
  template <class AF, class NF, class FirstArc>
  bool step_forward(const G& g, const AF& arc_ok, const NF& node_ok, const FirstArc& first_arc) {
    const NodeId x = forward_.back();
    forward_.pop_back();
    bool met = false;
    const auto enter = [&](ArcId a) {
      if (!arc_ok(a)) return;
      const NodeId y = g.head(a);
      if (mark_[y.index()] == behind_) met = true;
      if (met || mark_[y.index()] == ahead_ || !node_ok(y)) return;
      mark_[y.index()] = ahead_;
      forward_.push_back(y);
    };
    // Pushed last, so taken next: the hint leads depth first straight on.
    const ArcId hint = first_arc(x);
    bool hinted = false;
    for (ArcId a : g.out_arcs(x)) {
      if (a == hint) {
        hinted = true;
      } else {
        enter(a);
      }
    }
    if (hinted) enter(hint);
    return met;
  }

  // One node off the backward stack, its unseen tails onto it; true where one is marked ahead.
  template <class AF, class NF>
  bool step_backward(const G& g, const AF& arc_ok, const NF& node_ok) {
    const NodeId y = backward_.back();
    backward_.pop_back();
    for (ArcId a : g.in_arcs(y)) {
      if (!arc_ok(a)) continue;
      const NodeId x = g.tail(a);
      if (mark_[x.index()] == ahead_) return true;  // (s is marked ahead)
      if (mark_[x.index()] == behind_ || !node_ok(x)) continue;
      mark_[x.index()] = behind_;
      backward_.push_back(x);
    }
    return false;
  }

  std::vector<std::uint32_t> mark_;  // by node: ahead_ if the forward side saw it, behind_ if the
                                     // backward side did
  std::uint32_t ahead_ = 0, behind_ = 1;
  std::vector<NodeId> forward_, backward_;
};

}  // namespace dynroute::detail
