#include "sratrl/env/parallel_chunks.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>
#include <vector>

namespace sratrl::env {

#if defined(__SANITIZE_THREAD__)
void ParallelChunks(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body, Partition) {
  const std::size_t threads =
      std::min(n, static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency())));
  if (threads <= 1) {
    if (n > 0) body(0, n);
    return;
  }
  std::vector<std::thread> workers;
  for (std::size_t t = 1; t < threads; ++t) workers.emplace_back([&, t] { body(t * n / threads, (t + 1) * n / threads); });
  body(0, n / threads);
  for (std::thread& w : workers) w.join();
}
#else
void ParallelChunks(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body, Partition partition) {
  const tbb::blocked_range<std::size_t> all(0, n);
  const auto chunk = [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); };
  if (partition == Partition::kStatic)
    tbb::parallel_for(all, chunk, tbb::static_partitioner());
  else
    tbb::parallel_for(all, chunk);
}
#endif

}  // namespace sratrl::env
