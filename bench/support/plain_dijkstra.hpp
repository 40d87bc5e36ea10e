// The reference the foundation issue measures against: a plain, hand-written CSR Dijkstra with a
// binary heap (std::priority_queue, lazy deletion), the way one writes it without a library.
// Written for this comparison; it allocates its arrays once, like dynroute's query objects.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace dynroute::bench {

template <class Weight = std::uint32_t>
struct PlainCsr {
  std::vector<std::uint32_t> first_out;  // n + 1
  std::vector<std::uint32_t> head;       // m
  std::vector<Weight> weight;            // m
};

template <class Weight = std::uint32_t, class Dist = std::int64_t>
class PlainDijkstra {
  static constexpr Dist unreached = std::numeric_limits<Dist>::max();

 public:
  explicit PlainDijkstra(const PlainCsr<Weight>& g)
      : g_(g), dist_(g.first_out.size() - 1, unreached) {
    touched_.reserve(dist_.size());
  }

  // The s-t distance, or -1 if t is unreachable.
  Dist run(std::uint32_t s, std::uint32_t t) {
    for (std::uint32_t v : touched_) dist_[v] = unreached;
    touched_.clear();
    using Item = std::pair<Dist, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    dist_[s] = 0;
    touched_.push_back(s);
    q.push({0, s});
    while (!q.empty()) {
      const auto [d, u] = q.top();
      q.pop();
      if (d > dist_[u]) continue;
      if (u == t) return d;
      for (std::uint32_t a = g_.first_out[u]; a < g_.first_out[u + 1]; ++a) {
        const std::uint32_t v = g_.head[a];
        const Dist dv = d + g_.weight[a];
        if (dv < dist_[v]) {
          if (dist_[v] == unreached) touched_.push_back(v);
          dist_[v] = dv;
          q.push({dv, v});
        }
      }
    }
    return -1;
  }

 private:
  const PlainCsr<Weight>& g_;
  std::vector<Dist> dist_;
  std::vector<std::uint32_t> touched_;
};

}  // namespace dynroute::bench
