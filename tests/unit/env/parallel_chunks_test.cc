#include "sratrl/env/parallel_chunks.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <vector>

namespace sratrl::env {
namespace {

// Each index is visited exactly once, by chunks that do not overlap, for sizes around the thread count.
void ExpectEveryIndexOnce(Partition partition) {
  for (std::size_t n : {0u, 1u, 2u, 3u, 7u, 64u, 1001u}) {
    std::vector<int> visits(n, 0);
    ParallelChunks(n, [&](std::size_t begin, std::size_t end) {
      ASSERT_LE(begin, end);
      ASSERT_LE(end, n);
      for (std::size_t i = begin; i < end; ++i) ++visits[i];
    }, partition);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(visits[i], 1) << "n " << n << " index " << i;
  }
}

TEST(ParallelChunksTest, VisitsEveryIndexExactlyOnce) { ExpectEveryIndexOnce(Partition::kAuto); }
TEST(ParallelChunksTest, VisitsEveryIndexExactlyOnceStaticallyPartitioned) { ExpectEveryIndexOnce(Partition::kStatic); }

TEST(ParallelChunksTest, WritesInChunksAreVisibleAfterTheReturn) {
  tbb::task_arena arena(4);
  std::vector<double> out(4096, 0.0);
  arena.execute([&] {
    ParallelChunks(out.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) out[i] = 0.5 * static_cast<double>(i);
    });
  });
  for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], 0.5 * static_cast<double>(i));
}

}  // namespace
}  // namespace sratrl::env
