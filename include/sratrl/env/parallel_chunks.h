// One parallel loop for the env layer (BatchedEnv's steps, scripted-policy measurements).
#pragma once

#include <cstddef>
#include <functional>

namespace sratrl::env {

enum class Partition { kAuto, kStatic };

/// Calls body(begin, end) on disjoint chunks that cover [0, n), concurrently on the current TBB arena's threads,
/// and returns when every chunk is done. Under ThreadSanitizer the chunks run on std::threads instead: Debian's
/// libtbb is not instrumented, so TSan cannot see how TBB hands its tasks between threads and reports that
/// hand-over as races in whatever code reads the task (CI of stops 35 and 36). Thread creation and join are edges
/// it sees, so a race between chunks is still found.
void ParallelChunks(std::size_t n, const std::function<void(std::size_t begin, std::size_t end)>& body,
                    Partition partition = Partition::kAuto);

}  // namespace sratrl::env
