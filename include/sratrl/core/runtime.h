// Process-wide runtime settings for the learning code, applied at start-up.
#pragma once

#include <string>

namespace sratrl {

/// Keeps glibc's malloc from returning and re-faulting the activation buffers of every gradient step (large
/// mmap/trim thresholds); measured to be worth several times in step time on this machine (issue #3).
void TuneAllocator();

/// The BLAS library mapped into this process ("openblas", "reference" or "unknown"), read from /proc/self/maps.
[[nodiscard]] std::string LoadedBlas();

}  // namespace sratrl
