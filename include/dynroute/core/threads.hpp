// A fixed split of independent work over a few threads, for batches whose results must not
// depend on the thread count.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace dynroute::detail {

// Calls work(i, worker) for every i < count, worker w < threads taking i = w, w + threads, ...;
// the calling thread is worker 0. `work` must not throw.
template <class Work>
void for_each_on_threads(std::size_t count, std::size_t threads, const Work& work) {
  threads = std::max<std::size_t>(1, std::min(threads, count));
  std::vector<std::jthread> helpers;
  for (std::size_t w = 1; w < threads; ++w) {
    helpers.emplace_back([&work, w, threads, count] {
      for (std::size_t i = w; i < count; i += threads) work(i, w);
    });
  }
  for (std::size_t i = 0; i < count; i += threads) work(i, 0);
}  // the helpers join here

}  // namespace dynroute::detail
