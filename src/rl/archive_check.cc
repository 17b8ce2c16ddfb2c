// LibTorch 1.13 imports an archive's TorchScript code with its script compiler, which crashes on some malformed
// sources (found by fuzz/checkpoint.cc: a class with an unknown attribute assignment, `__buffErs__ = []`, is a SEGV
// in ScriptTypeParser::parseClassConstant). The archives this program writes hold a narrow subset: one class per
// file declaring attributes and their types. Anything else is refused before LibTorch sees it.
#include <caffe2/serialize/inline_container.h>
#include <fmt/format.h>
#include <unzip.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "checkpoint_io.h"

namespace sratrl::rl {
namespace {

// The debug-info pickle LibTorch writes for each of our code files (no source ranges), and the constants table.
const std::string kDebugPkl(
    "\x80\x02X\x18\x00\x00\x00"
    "FORMAT_WITH_STRING_TABLEq\x00X\x00\x00\x00\x00q\x01\x85q\x02K\x00"
    "ctorch.jit._pickle\nbuild_intlist\nq\x03(](etRK\x00K\x00\x87q\x04K\x00K\x00\x87K\x00\x87\x85q\x05\x87.",
    106);
const std::string kConstantsPkl("\x80\x02).", 4);

bool Digits(std::string_view s, std::size_t max) {
  return !s.empty() && s.size() <= max && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool Eat(std::string_view& s, std::string_view prefix) {
  if (!s.starts_with(prefix)) return false;
  s.remove_prefix(prefix.size());
  return true;
}

bool RecordNameAllowed(std::string_view n) {
  if (n == "data.pkl" || n == "constants.pkl" || n == "version" || n == "code/__torch__.py" ||
      n == "code/__torch__.py.debug_pkl") {
    return true;
  }
  if (Eat(n, "data/")) return Digits(n, 9);
  if (!Eat(n, "code/__torch__/___torch_mangle_")) return false;
  if (n.ends_with(".py.debug_pkl")) {
    n.remove_suffix(13);
  } else if (n.ends_with(".py")) {
    n.remove_suffix(3);
  } else {
    return false;
  }
  return Digits(n, 6);
}

// A declared type: -2 for a plain one, N for the class __torch__.___torch_mangle_N.Module, -3 for anything else.
int TypeOf(std::string_view t) {
  for (const char* plain : {"Tensor", "str", "int", "float", "bool", "Tuple[float, float]"}) {
    if (t == plain) return -2;
  }
  if (!Eat(t, "__torch__.___torch_mangle_") || !t.ends_with(".Module")) return -3;
  t.remove_suffix(7);
  return Digits(t, 6) ? std::stoi(std::string(t)) : -3;
}

// A quoted name without quotes or backslashes inside: "..."
bool EatQuoted(std::string_view& s) {
  if (!Eat(s, "\"")) return false;
  const std::size_t end = s.find_first_of("\"\\");
  if (end == std::string_view::npos || s[end] != '"') return false;
  s.remove_prefix(end + 1);
  return true;
}

bool Identifier(std::string_view s) {
  return !s.empty() && !(s[0] >= '0' && s[0] <= '9') && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// One line of a class body: the class it names (-2: none), or -3 when it is not a declaration this program writes.
int DeclarationLine(std::string_view line) {
  if (line.empty() || line == "  __annotations__ = []") return -2;
  if (Eat(line, "  __parameters__ = [") || Eat(line, "  __buffers__ = [")) {
    while (!line.empty() && line[0] == '"') {
      if (!EatQuoted(line) || !Eat(line, ", ")) return -3;
    }
    return line == "]" ? -2 : -3;
  }
  if (Eat(line, "  __annotations__[")) return EatQuoted(line) && Eat(line, "] = ") ? TypeOf(line) : -3;
  if (!Eat(line, "  ")) return -3;
  const std::size_t colon = line.find(" : ");
  return colon != std::string_view::npos && Identifier(line.substr(0, colon)) ? TypeOf(line.substr(colon + 3)) : -3;
}

// The class a code record defines: -1 for code/__torch__.py, N for ___torch_mangle_N.
int ClassOf(const std::string& name) {
  if (name == "code/__torch__.py") return -1;
  const std::size_t at = name.rfind('_') + 1;
  return std::stoi(name.substr(at, name.size() - 3 - at));
}

// LibTorch's reader skips the zip's CRC-32 checks (its miniz is built without them), so a file with a flipped bit
// loaded as if whole. minizip checks each record's CRC once the record has been read to its end.
void CheckArchiveIntegrity(const std::string& path) {
  auto damaged = [&](const std::string& why) {
    throw InputError(fmt::format("corrupt checkpoint '{}': {} (the file is damaged)", path, why));
  };
  const std::unique_ptr<void, int (*)(unzFile)> zip(unzOpen64(path.c_str()), unzClose);
  if (zip == nullptr) damaged("not a zip archive");
  std::vector<char> chunk(1 << 16);
  int rc = unzGoToFirstFile(zip.get());
  while (rc == UNZ_OK) {
    char name[1024] = {};
    if (unzGetCurrentFileInfo64(zip.get(), nullptr, name, sizeof(name) - 1, nullptr, 0, nullptr, 0) != UNZ_OK ||
        unzOpenCurrentFile(zip.get()) != UNZ_OK) {
      damaged(fmt::format("record '{}' cannot be read", name));
    }
    int n = 0;
    while ((n = unzReadCurrentFile(zip.get(), chunk.data(), static_cast<unsigned>(chunk.size()))) > 0) {
    }
    const int closed = unzCloseCurrentFile(zip.get());
    if (n < 0) damaged(fmt::format("record '{}' cannot be read", name));
    if (closed == UNZ_CRCERROR) damaged(fmt::format("record '{}' fails its CRC-32 check", name));
    if (closed != UNZ_OK) damaged(fmt::format("record '{}' cannot be read", name));
    rc = unzGoToNextFile(zip.get());
  }
  if (rc != UNZ_END_OF_LIST_OF_FILE) damaged("its list of records is damaged");
}

}  // namespace

void CheckArchiveRecords(const std::string& path) {
  CheckArchiveIntegrity(path);
  auto refuse = [&](const std::string& why) {
    throw InputError(fmt::format("corrupt checkpoint '{}': {} (not an archive this program writes)", path, why));
  };
  std::map<int, std::set<int>> refs;  // class -> the mangled classes its attributes name
  try {
    caffe2::serialize::PyTorchStreamReader reader(path);
    for (const std::string& name : reader.getAllRecords()) {
      if (!RecordNameAllowed(name)) refuse(fmt::format("unexpected record '{}'", name));
      const bool debug = name.ends_with(".debug_pkl");
      if (!debug && !name.starts_with("code/") && name != "constants.pkl" && name != "version") continue;
      auto [data, size] = reader.getRecord(name);
      const std::string text(static_cast<const char*>(data.get()), size);
      if (debug || name == "constants.pkl") {
        if (text != (debug ? kDebugPkl : kConstantsPkl)) refuse(fmt::format("unexpected contents of '{}'", name));
        continue;
      }
      if (name == "version") {
        if (!text.ends_with('\n') || !Digits(std::string_view(text).substr(0, text.size() - 1), 3)) {
          refuse("unexpected version record");
        }
        continue;
      }
      std::istringstream lines(text);
      std::string line;
      int n = 0;
      std::set<int>& to = refs[ClassOf(name)];
      while (std::getline(lines, line)) {
        ++n;
        const int named = n == 1 ? (line == "class Module(Module):" ? -2 : -3) : DeclarationLine(line);
        if (named == -3) refuse(fmt::format("'{}' line {} is not a declaration", name, n));
        if (named >= 0) to.insert(named);
      }
      if (n == 0) refuse(fmt::format("'{}' is empty", name));
    }
  } catch (const c10::Error& e) {
    throw CorruptCheckpoint(path, e);
  }
  if (refs.count(-1) == 0) refuse("no code/__torch__.py");
  // Every class named must be defined, and no class may contain itself (LibTorch would recurse).
  std::map<int, int> state;  // 1 on the path, 2 done
  const std::function<void(int)> visit = [&](int c) {
    state[c] = 1;
    for (const int d : refs[c]) {
      if (refs.count(d) == 0) refuse(fmt::format("a class names ___torch_mangle_{}, which is not defined", d));
      if (state[d] == 1) refuse(fmt::format("class ___torch_mangle_{} contains itself", d));
      if (state[d] == 0) visit(d);
    }
    state[c] = 2;
  };
  for (const auto& [c, unused] : refs) {
    if (state[c] == 0) visit(c);
  }
}

}  // namespace sratrl::rl
