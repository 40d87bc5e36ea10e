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

struct PlainCsr {
  std::vector<std::uint32_t> first_out;  // n + 1
  std::vector<std::uint32_t> head;       // m
  std::vector<std::uint32_t> weight;     // m
};

class PlainDijkstra {
 public:
  explicit PlainDijkstra(const PlainCsr& g)
      : g_(g), dist_(g.first_out.size() - 1, std::numeric_limits<std::int64_t>::max()) {}

  std::int64_t run(std::uint32_t s, std::uint32_t t) {
    for (std::uint32_t v : touched_) dist_[v] = std::numeric_limits<std::int64_t>::max();
    touched_.clear();
    using Item = std::pair<std::int64_t, std::uint32_t>;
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
        const std::int64_t dv = d + g_.weight[a];
        if (dv < dist_[v]) {
          if (dist_[v] == std::numeric_limits<std::int64_t>::max()) touched_.push_back(v);
          dist_[v] = dv;
          q.push({dv, v});
        }
      }
    }
    return -1;
  }

 private:
  const PlainCsr& g_;
  std::vector<std::int64_t> dist_;
  std::vector<std::uint32_t> touched_;
};

}  // namespace dynroute::bench
