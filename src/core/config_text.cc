#include "sratrl/core/config_text.h"

#include <fmt/format.h>

#include <string>

#include "sratrl/core/check.h"

namespace sratrl {

// A scan with TOML's lexical states only: strings and comments skipped, a stack of the open arrays ('[') and inline
// tables ('{'), and whether the scan is in a key (line start, a header, after '{' or ',' in an inline table).
void CheckConfigText(std::string_view text, const std::string& source) {
  if (text.size() > kMaxConfigBytes) {
    throw InputError(fmt::format("{}: {} bytes is not a config file (the limit is {} bytes)", source, text.size(),
                                 kMaxConfigBytes));
  }
  int line = 1, key_parts = 1;
  bool in_key = true;
  std::string open;  // the open arrays and inline tables, innermost last
  std::size_t i = 0;
  const auto starts = [&](std::string_view s) { return text.substr(i, s.size()) == s; };
  const auto skip_string = [&](std::string_view quote, bool escapes) {
    i += quote.size();
    while (i < text.size() && !starts(quote)) {
      if (text[i] == '\n') ++line;
      i += (escapes && text[i] == '\\') ? 2 : 1;
    }
    i += quote.size();
  };
  const auto start_key = [&] { in_key = true, key_parts = 1; };
  while (i < text.size()) {
    const char ch = text[i];
    if (starts("\"\"\"") || starts("'''")) {
      skip_string(text.substr(i, 3), ch == '"');
      continue;
    }
    if (ch == '"' || ch == '\'') {
      skip_string(text.substr(i, 1), ch == '"');
      continue;
    }
    if (ch == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      continue;
    }
    ++i;
    if (ch == '\n') {
      ++line;
      if (open.empty()) start_key();
    } else if (in_key) {
      if (ch == '.' && ++key_parts > kMaxConfigKeyParts) {
        throw InputError(fmt::format("{}:{}: a key or table header of more than {} dotted parts", source, line,
                                     kMaxConfigKeyParts));
      }
      if (ch == '=' || ch == ']') in_key = false;
      if (ch == '}' && !open.empty()) open.pop_back(), in_key = false;  // an empty inline table
    } else if (ch == '[' || ch == '{') {
      open.push_back(ch);
      if (open.size() > static_cast<std::size_t>(kMaxConfigNesting)) {
        throw InputError(fmt::format("{}:{}: arrays or inline tables nested more than {} deep", source, line,
                                     kMaxConfigNesting));
      }
      if (ch == '{') start_key();
    } else if ((ch == ']' || ch == '}') && !open.empty()) {
      open.pop_back();
    } else if (ch == ',' && !open.empty() && open.back() == '{') {
      start_key();
    }
  }
}

}  // namespace sratrl
