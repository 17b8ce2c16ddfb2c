// Atomic file writes: write a temp file next to the target, then rename over it, so a crash or bad input never
// leaves a half-written or destroyed file.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace sratrl {

/// Creates the folder `path` goes into (every writer does, so an output path means the same to each); throws
/// InputError naming `path` when it cannot.
void CreateParentFolder(const std::string& path);

/// Where a writer of `path` writes: `path` itself, or, when it is a symbolic link (a chain of them, dangling or
/// not), the file it points to, so a link given as an output is written through and stays a link. Throws InputError
/// naming `path` when what is there (or at the link's end) is not a regular file: a folder, a device such as
/// /dev/full or /dev/null, a FIFO or a socket is refused, never replaced by a file.
[[nodiscard]] std::string OutputFileTarget(const std::string& path);

/// Streams `write` into PATH.tmp (creating PATH's folder) and renames it onto PATH, so a kill never leaves a
/// half-written file. PATH goes through OutputFileTarget first (a link is written through; what is not a regular
/// file is refused). A failed write (a full disk, a file-size limit, an unwritable folder) or an exception from
/// `write` removes the temporary file, leaves PATH as it was and throws InputError naming PATH and the cause in one
/// line. Every write reaches the stream's buffer, whatever the disk says (a writer such as LibTorch's zip writer
/// that cannot take a failing stream is never shown one); the first failure is reported after `write` returns.
void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Writes `content` to `path` atomically, as above.
void WriteFileAtomic(const std::string& path, std::string_view content);

/// Reads a whole file; throws InputError naming the path if it cannot be read.
[[nodiscard]] std::string ReadFile(const std::string& path);

}  // namespace sratrl
