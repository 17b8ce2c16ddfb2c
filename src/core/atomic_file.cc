#include "sratrl/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sratrl/core/check.h"

namespace sratrl {

void WriteFileAtomic(const std::string& path, std::string_view content) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(target.parent_path(), ec);
    if (ec) throw InputError("cannot create the folder of '" + path + "': " + ec.message());
  }
  const std::string tmp = path + ".tmp";
  // A failed write (full disk, file-size limit, unwritable folder) removes the temporary file and leaves PATH as it
  // was; the message names PATH and the cause.
  auto fail = [&](const std::string& why) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError("cannot write '" + path + "': " + why);
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) fail(std::strerror(errno));
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;  // (a delayed write error shows here)
  if (!written || !closed) fail(std::strerror(written ? errno : write_errno));
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) fail(ec.message());
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace sratrl
