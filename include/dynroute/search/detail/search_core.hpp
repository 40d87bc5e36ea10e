// Internals shared by the label-setting searches: distance labels that reset in O(touched), a lazy
// binary heap with a deterministic tie-break, weight and id checks.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/search/path.hpp"

namespace dynroute::detail {

template <class Dist>
constexpr Dist infinity() noexcept {
  if constexpr (std::numeric_limits<Dist>::has_infinity) {
    return std::numeric_limits<Dist>::infinity();
  } else {
    return std::numeric_limits<Dist>::max();
  }
}

// Throws unless w is a usable arc weight (>= 0; NaN and negatives are rejected).
template <class W>
inline void check_weight(ArcId a, W w) {
  if constexpr (std::is_signed_v<W> || std::is_floating_point_v<W>) {
    if (!(w >= W(0))) {
      throw InvalidArgument("arc " + to_string(a) + " has weight " + number_to_string(w) +
                            "; weights must be >= 0 and not NaN");
    }
  }
}

inline void check_node(NodeId v, std::size_t num_nodes, const char* role) {
  if (!v.valid() || v.index() >= num_nodes) {
    throw InvalidArgument(std::string(role) + " node " + to_string(v) +
                          " is out of range: the graph has " + std::to_string(num_nodes) +
                          " nodes");
  }
}

struct ZeroPotential {
  constexpr int operator()(NodeId) const noexcept { return 0; }
};

// Throws unless an endpoint's offset is >= 0 and finite.
template <class Dist>
void check_offset(const Endpoint<Dist>& e, std::size_t index, const char* role) {
  bool ok = e.offset >= Dist(0);
  if constexpr (std::is_floating_point_v<Dist>) {
    ok = ok && std::isfinite(e.offset);
  } else {  // far from the "unreached" marker (the maximum), so that sums cannot overflow
    ok = ok && e.offset <= infinity<Dist>() / 4;
  }
  if (!ok) {
    throw InvalidArgument(std::string(role) + " #" + std::to_string(index) + " (node " +
                          to_string(e.node) + ") has offset " + number_to_string(e.offset) +
                          "; offsets must be >= 0 and finite" +
                          (std::is_integral_v<Dist> ? " (at most max / 4)" : ""));
  }
}

// Distances and parent arcs by node; reset() costs O(nodes touched since the last reset).
template <class Dist>
class Labels {
 public:
  void prepare(std::size_t n) {
    if (dist_.size() != n) {
      dist_.assign(n, infinity<Dist>());
      parent_.assign(n, ArcId::invalid());
      // Size the touched list for the worst case and fault its pages in now, not during a query.
      touched_.assign(n, NodeId::invalid());
      touched_.clear();
    } else {
      reset();
    }
  }
  // Parents need no reset: set() writes one with every distance, and an unreached node's parent
  // is never read.
  void reset() noexcept {
    for (NodeId v : touched_) dist_[v.index()] = infinity<Dist>();
    touched_.clear();
  }
  bool reached(NodeId v) const noexcept { return dist_[v.index()] != infinity<Dist>(); }
  Dist dist(NodeId v) const noexcept { return dist_[v.index()]; }
  ArcId parent(NodeId v) const noexcept { return parent_[v.index()]; }
  void set(NodeId v, Dist d, ArcId parent) {
    if (dist_[v.index()] == infinity<Dist>()) touched_.push_back(v);
    dist_[v.index()] = d;
    parent_[v.index()] = parent;
  }
  std::size_t size() const noexcept { return dist_.size(); }
  const std::vector<NodeId>& touched() const noexcept { return touched_; }

 private:
  std::vector<Dist> dist_;
  std::vector<ArcId> parent_;
  std::vector<NodeId> touched_;
};

// A 4-ary min-heap of (key, node) with lazy deletion (stale entries are skipped by the caller):
// half the depth of a binary heap, and the four children of a node share a cache line. Equal keys
// pop in increasing node id, so every search is deterministic.
template <class Key>
class LazyHeap {
 public:
  struct Entry {
    Key key;
    NodeId node;
  };
  void clear() noexcept { items_.clear(); }
  // Room for n entries, with its pages faulted in now rather than during the first query.
  void reserve(std::size_t n) {
    items_.assign(n, Entry{Key(), NodeId::invalid()});
    items_.clear();
  }
  bool empty() const noexcept { return items_.empty(); }
  const Entry& top() const noexcept { return items_.front(); }
  void push(Key key, NodeId v) {
    const Entry e{key, v};
    std::size_t i = items_.size();
    items_.push_back(e);
    while (i > 0) {
      const std::size_t parent = (i - 1) / arity;
      if (!before(e, items_[parent])) break;
      items_[i] = items_[parent];
      i = parent;
    }
    items_[i] = e;
  }
  Entry pop() {
    const Entry top = items_.front();
    const Entry last = items_.back();
    items_.pop_back();
    const std::size_t n = items_.size();
    if (n == 0) return top;
    std::size_t i = 0;
    for (;;) {
      const std::size_t first = arity * i + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + arity, n);
      for (std::size_t c = first + 1; c < end; ++c) {
        if (before(items_[c], items_[best])) best = c;
      }
      if (!before(items_[best], last)) break;
      items_[i] = items_[best];
      i = best;
    }
    items_[i] = last;
    return top;
  }

 private:
  static constexpr std::size_t arity = 4;
  static bool before(const Entry& a, const Entry& b) noexcept {
    return a.key < b.key || (a.key == b.key && a.node < b.node);
  }
  std::vector<Entry> items_;
};

// Relaxes the out-arcs of u, settled at distance du, that the filters allow (checking each weight);
// for every node whose label it lowers it updates the label, then calls improved(v, dv).
// The one relaxation loop of Dijkstra, A*, the bidirectional search and the reverse tree.
template <class G, class Dist, class W, class AF, class NF, class OnImprove>
void relax_out_arcs(const G& g, NodeId u, Dist du, const W& w, const AF& arc_ok, const NF& node_ok,
                    Labels<Dist>& labels, OnImprove&& improved) {
  for (ArcId a : g.out_arcs(u)) {
    if (!arc_ok(a)) continue;
    const auto wa = w(a);
    check_weight(a, wa);
    const NodeId v = g.head(a);
    if (!node_ok(v)) continue;
    const Dist dv = du + static_cast<Dist>(wa);
    if (dv < labels.dist(v)) {
      labels.set(v, dv, a);
      improved(v, dv);
    }
  }
}

// Clears labels and heap for a new search over g's nodes.
template <class G, class Dist>
void begin_search(const G& g, Labels<Dist>& labels, LazyHeap<Dist>& heap) {
  labels.prepare(g.num_nodes());
  heap.clear();
}

// Labels the sources of a new search (checked: ids, offsets, no node twice) and queues them.
template <class Dist, class P>
void seed_sources(std::size_t num_nodes, Labels<Dist>& labels, LazyHeap<Dist>& heap,
                  std::span<const Endpoint<Dist>> sources, const P& potential) {
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const Endpoint<Dist>& e = sources[i];
    check_node(e.node, num_nodes, "source");
    check_offset(e, i, "source");
    if (labels.reached(e.node)) {
      throw InvalidArgument("source node " + to_string(e.node) +
                            " is listed twice; give each node once");
    }
    labels.set(e.node, e.offset, ArcId::invalid());
    heap.push(e.offset + static_cast<Dist>(potential(e.node)), e.node);
  }
}

// The label-setting loop (Dijkstra, or A* with a consistent potential) over the queued nodes:
// stop(u, du) is asked before each node u is settled and ends the search by returning true.
template <class G, class Dist, class W, class AF, class NF, class P, class Stop>
void settle_until(const G& g, Labels<Dist>& labels, LazyHeap<Dist>& heap, const W& w,
                  const AF& arc_ok, const NF& node_ok, const P& potential, Stop&& stop) {
  // key(v) = dist(v) + potential(v); without a potential no addition (x + 0.0 is not free).
  auto key = [&](NodeId v, Dist d) {
    if constexpr (std::is_same_v<P, ZeroPotential>) {
      return d;
    } else {
      return d + static_cast<Dist>(potential(v));
    }
  };
  while (!heap.empty()) {
    const auto [popped_key, u] = heap.pop();
    const Dist du = labels.dist(u);
    if (popped_key > key(u, du)) continue;  // stale entry
    if (stop(u, du)) return;
    relax_out_arcs(g, u, du, w, arc_ok, node_ok, labels,
                   [&](NodeId v, Dist dv) { heap.push(key(v, dv), v); });
  }
}

// One label-setting search from s until t is settled (t invalid: until the heap is empty or the
// next distance exceeds `bound`). Returns whether t was settled.
template <class G, class Dist, class W, class AF, class NF, class P>
bool label_setting(const G& g, Labels<Dist>& labels, LazyHeap<Dist>& heap, const W& w, NodeId s,
                   NodeId t, const AF& arc_ok, const NF& node_ok, const P& potential, Dist bound) {
  check_node(s, g.num_nodes(), "source");
  if (t.valid()) check_node(t, g.num_nodes(), "target");
  begin_search(g, labels, heap);
  labels.set(s, Dist(0), ArcId::invalid());
  heap.push(static_cast<Dist>(potential(s)), s);
  bool found = false;
  settle_until(g, labels, heap, w, arc_ok, node_ok, potential, [&](NodeId u, Dist du) {
    found = u == t;
    return found || du > bound;
  });
  return found;
}

// The offsets of a query's sources or targets by node; reset in O(endpoints).
template <class Dist>
class EndpointSet {
 public:
  // Checked: ids, offsets, no node twice. `role` names them in messages ("source", "target").
  void assign(std::span<const Endpoint<Dist>> ends, std::size_t num_nodes, const char* role) {
    clear();
    if (offset_.size() != num_nodes) offset_.assign(num_nodes, infinity<Dist>());
    for (std::size_t i = 0; i < ends.size(); ++i) {
      const Endpoint<Dist>& e = ends[i];
      check_node(e.node, num_nodes, role);
      check_offset(e, i, role);
      if (contains(e.node)) {
        throw InvalidArgument(std::string(role) + " node " + to_string(e.node) +
                              " is listed twice; give each node once");
      }
      offset_[e.node.index()] = e.offset;
      nodes_.push_back(e.node);
    }
  }
  void clear() noexcept {
    for (NodeId v : nodes_) offset_[v.index()] = infinity<Dist>();
    nodes_.clear();
  }
  bool contains(NodeId v) const noexcept { return offset_[v.index()] != infinity<Dist>(); }
  Dist offset(NodeId v) const noexcept { return offset_[v.index()]; }
  const std::vector<NodeId>& nodes() const noexcept { return nodes_; }

 private:
  std::vector<Dist> offset_;
  std::vector<NodeId> nodes_;
};

// A search from the seeded sources to the nearest of `targets` counting their offsets: settles
// nodes until the next distance reaches the best total found. Returns the best target (invalid if
// none is reachable) and its total cost.
template <class G, class Dist, class W, class AF, class NF, class P>
std::pair<NodeId, Dist> settle_to_targets(const G& g, Labels<Dist>& labels, LazyHeap<Dist>& heap,
                                          const W& w, const EndpointSet<Dist>& targets,
                                          const AF& arc_ok, const NF& node_ok, const P& potential) {
  NodeId best_target = NodeId::invalid();
  Dist best = infinity<Dist>();
  settle_until(g, labels, heap, w, arc_ok, node_ok, potential, [&](NodeId u, Dist du) {
    if (!(du < best)) return true;
    if (targets.contains(u) && du + targets.offset(u) < best) {
      best = du + targets.offset(u);
      best_target = u;
    }
    return false;
  });
  return {best_target, best};
}

// The path from the search root to v along parent arcs, written into `out` (its memory reused);
// v must be reached. The cost is v's label.
template <class G, class Dist>
void extract_path(const G& g, const Labels<Dist>& labels, NodeId v, Path<Dist>& out) {
  out.nodes.clear();
  out.arcs.clear();
  out.cost = labels.dist(v);
  for (NodeId x = v;;) {
    out.nodes.push_back(x);
    const ArcId a = labels.parent(x);
    if (!a.valid()) break;
    out.arcs.push_back(a);
    x = g.tail(a);
  }
  std::reverse(out.nodes.begin(), out.nodes.end());
  std::reverse(out.arcs.begin(), out.arcs.end());
}

template <class G, class Dist>
Path<Dist> extract_path(const G& g, const Labels<Dist>& labels, NodeId v) {
  Path<Dist> p;
  extract_path(g, labels, v, p);
  return p;
}

}  // namespace dynroute::detail
