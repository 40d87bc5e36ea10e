// ReverseView: the transpose of a BidirectionalDigraph, without copying it. Arc ids are the
// original ones, so a metric of the graph is a metric of its reverse; head and tail swap.
#pragma once

#include "dynroute/graph/concepts.hpp"

namespace dynroute {

template <BidirectionalDigraph G>
class ReverseView {
 public:
  explicit ReverseView(const G& g) noexcept : g_(&g) {}
  std::size_t num_nodes() const noexcept { return g_->num_nodes(); }
  std::size_t num_arcs() const noexcept { return g_->num_arcs(); }
  decltype(auto) out_arcs(NodeId v) const noexcept { return g_->in_arcs(v); }
  decltype(auto) in_arcs(NodeId v) const noexcept { return g_->out_arcs(v); }
  NodeId head(ArcId a) const noexcept { return g_->tail(a); }
  NodeId tail(ArcId a) const noexcept { return g_->head(a); }
  const G& base() const noexcept { return *g_; }

 private:
  const G* g_;
};

template <BidirectionalDigraph G>
ReverseView<G> reverse(const G& g) noexcept {
  return ReverseView<G>(g);
}

}  // namespace dynroute
