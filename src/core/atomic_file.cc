#include "sratrl/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <streambuf>

#include "sratrl/core/check.h"

namespace sratrl {
namespace {

// Passes every write to the file and remembers the first failure instead of failing the stream.
class RecordingFileBuf : public std::streambuf {
 public:
  explicit RecordingFileBuf(std::FILE* f) : f_(f) {}
  [[nodiscard]] int error() const { return error_; }

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n <= 0) return 0;  // (LibTorch writes empty chunks from a null pointer; fwrite's is declared non-null)
    if (error_ == 0 && std::fwrite(s, 1, static_cast<std::size_t>(n), f_) != static_cast<std::size_t>(n)) {
      error_ = errno != 0 ? errno : EIO;
    }
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      const char ch = traits_type::to_char_type(c);
      xsputn(&ch, 1);
    }
    return traits_type::not_eof(c);
  }

 private:
  std::FILE* f_;
  int error_ = 0;
};

}  // namespace

void CreateParentFolder(const std::string& path) {
  const std::filesystem::path target(path);
  if (!target.has_parent_path()) return;
  std::error_code ec;
  std::filesystem::create_directories(target.parent_path(), ec);
  if (ec) throw InputError("cannot create the folder of '" + path + "': " + ec.message());
}

std::string OutputFileTarget(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path target(path);
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) throw InputError("cannot write '" + path + "': too many levels of symbolic links");
    const fs::path next = fs::read_symlink(target, ec);
    if (ec) throw InputError("cannot write '" + path + "': " + ec.message());
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  const fs::file_type type = fs::status(target, ec).type();
  if (type == fs::file_type::not_found || type == fs::file_type::regular) return target.string();
  if (ec) throw InputError("cannot write '" + path + "': " + ec.message());
  const char* what = type == fs::file_type::directory                                    ? "a folder"
                     : type == fs::file_type::character || type == fs::file_type::block ? "a device"
                     : type == fs::file_type::fifo                                      ? "a FIFO"
                     : type == fs::file_type::socket                                    ? "a socket"
                                                                                        : "something other than a regular file";
  const std::string via = target.string() == path ? "" : " (the symbolic link's target '" + target.string() + "')";
  throw InputError("cannot write '" + path + "'" + via + ": it is " + what +
                   ", and only a regular file is written; give the path of a file");
}

void WriteFileAtomic(const std::string& requested, const std::function<void(std::ostream&)>& write) {
  const std::string path = OutputFileTarget(requested);
  CreateParentFolder(path);
  const std::string tmp = path + ".tmp";
  auto fail = [&](const std::string& why) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError("cannot write '" + requested + "': " + why);
  };
  std::error_code tmp_ec;
  if (const auto t = std::filesystem::symlink_status(tmp, tmp_ec).type();
      t != std::filesystem::file_type::not_found && t != std::filesystem::file_type::regular) {
    throw InputError("cannot write '" + requested + "': its temporary name '" + tmp +
                     "' is taken by something other than a regular file");
  }
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) fail(std::strerror(errno));
  RecordingFileBuf buf(f);
  std::string thrown;
  try {
    std::ostream out(&buf);
    write(out);
    out.flush();
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  int error = buf.error();
  if (std::fflush(f) != 0 && error == 0) error = errno;
  if (std::fclose(f) != 0 && error == 0) error = errno;  // (a delayed write error shows here)
  if (error != 0) fail(std::strerror(error));
  if (!thrown.empty()) fail(thrown);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(ec.message());
}

void WriteFileAtomic(const std::string& path, std::string_view content) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace sratrl
