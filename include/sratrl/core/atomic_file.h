// Atomic file writes: write a temp file next to the target, then rename over it, so a crash or bad input never
// leaves a half-written or destroyed file.
#pragma once

#include <string>
#include <string_view>

namespace sratrl {

/// Writes `content` to `path` atomically; throws InputError on failure.
void WriteFileAtomic(const std::string& path, std::string_view content);

/// Reads a whole file; throws InputError naming the path if it cannot be read.
[[nodiscard]] std::string ReadFile(const std::string& path);

}  // namespace sratrl
