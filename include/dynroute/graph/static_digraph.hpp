// StaticDigraph: a compact CSR (compressed sparse row) digraph with a transposed index for in-arcs.
//
// Contract
//   Builds from an arc list (tail, head) in O(n + m) time (counting sort by tail; arcs with the
//   same tail keep their input order, so the build is deterministic). Arc ids are the CSR
//   positions; the build reports which ArcId each input arc received, so metrics given in input
//   order can be placed. Checked: every endpoint < num_nodes (InvalidArgument naming the arc and
//   the value), and the counts fit in 32 bits. Parallel arcs and self-loops are kept. Memory: 12
//   bytes per arc (head, tail, in-arc index) + 8 bytes per node.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "dynroute/core/error.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/graph/concepts.hpp"

namespace dynroute {

struct ArcEnds {
  NodeId tail;
  NodeId head;
};

class StaticDigraph {
 public:
  StaticDigraph() : first_out_(1, 0), first_in_(1, 0) {}

  // arc_of_input (optional) receives, for every input arc i, the ArcId it was given.
  StaticDigraph(std::size_t num_nodes, std::span<const ArcEnds> arcs,
                std::vector<ArcId>* arc_of_input = nullptr);

  std::size_t num_nodes() const noexcept { return first_out_.size() - 1; }
  std::size_t num_arcs() const noexcept { return head_.size(); }

  IdRange<ArcId> out_arcs(NodeId v) const noexcept {
    return {first_out_[v.index()], first_out_[v.index() + 1]};
  }
  std::span<const ArcId> in_arcs(NodeId v) const noexcept {
    return {in_arc_.data() + first_in_[v.index()], in_arc_.data() + first_in_[v.index() + 1]};
  }
  std::size_t out_degree(NodeId v) const noexcept { return out_arcs(v).size(); }
  std::size_t in_degree(NodeId v) const noexcept { return in_arcs(v).size(); }
  NodeId head(ArcId a) const noexcept { return head_[a.index()]; }
  NodeId tail(ArcId a) const noexcept { return tail_[a.index()]; }

  bool is_node(NodeId v) const noexcept { return v.valid() && v.index() < num_nodes(); }
  bool is_arc(ArcId a) const noexcept { return a.valid() && a.index() < num_arcs(); }

  // Bytes held by the topology (for the memory budget).
  std::size_t memory_bytes() const noexcept {
    return (first_out_.size() + first_in_.size()) * sizeof(std::uint32_t) +
           (head_.size() + tail_.size()) * sizeof(NodeId) + in_arc_.size() * sizeof(ArcId);
  }

 private:
  std::vector<std::uint32_t> first_out_;
  std::vector<NodeId> head_;
  std::vector<NodeId> tail_;
  std::vector<std::uint32_t> first_in_;
  std::vector<ArcId> in_arc_;
};

static_assert(BidirectionalDigraph<StaticDigraph>);

// ---------------------------------------------------------------------------------------------
// Implementation

inline StaticDigraph::StaticDigraph(std::size_t num_nodes, std::span<const ArcEnds> arcs,
                                    std::vector<ArcId>* arc_of_input) {
  constexpr std::size_t limit = std::numeric_limits<std::uint32_t>::max() - 1;
  if (num_nodes > limit) {
    throw InvalidArgument("StaticDigraph: " + std::to_string(num_nodes) +
                          " nodes exceed the 32-bit id range");
  }
  if (arcs.size() > limit) {
    throw InvalidArgument("StaticDigraph: " + std::to_string(arcs.size()) +
                          " arcs exceed the 32-bit id range");
  }
  for (std::size_t i = 0; i < arcs.size(); ++i) {
    for (NodeId end : {arcs[i].tail, arcs[i].head}) {
      if (!end.valid() || end.index() >= num_nodes) {
        throw InvalidArgument("StaticDigraph: arc " + std::to_string(i) + " has endpoint " +
                              to_string(end) + ", but the graph has " + std::to_string(num_nodes) +
                              " nodes");
      }
    }
  }
  const std::size_t m = arcs.size();
  first_out_.assign(num_nodes + 1, 0);
  first_in_.assign(num_nodes + 1, 0);
  for (const ArcEnds& a : arcs) {
    ++first_out_[a.tail.index() + 1];
    ++first_in_[a.head.index() + 1];
  }
  for (std::size_t v = 0; v < num_nodes; ++v) {
    first_out_[v + 1] += first_out_[v];
    first_in_[v + 1] += first_in_[v];
  }
  head_.resize(m);
  tail_.resize(m);
  in_arc_.resize(m);
  std::vector<std::uint32_t> next(first_out_.begin(), first_out_.end() - 1);
  if (arc_of_input != nullptr) arc_of_input->resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::uint32_t pos = next[arcs[i].tail.index()]++;
    head_[pos] = arcs[i].head;
    tail_[pos] = arcs[i].tail;
    if (arc_of_input != nullptr) (*arc_of_input)[i] = ArcId(pos);
  }
  // In-arcs in increasing arc id per head: deterministic.
  next.assign(first_in_.begin(), first_in_.end() - 1);
  for (std::uint32_t a = 0; a < m; ++a) in_arc_[next[head_[a].index()]++] = ArcId(a);
}

}  // namespace dynroute
