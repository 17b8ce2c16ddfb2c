#include "sratrl/experiments/run_csv.h"

#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"

namespace sratrl::experiments {

CsvColumns ReadCsvColumns(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  std::vector<std::string> names;
  CsvColumns columns;
  if (!std::getline(in, line)) return columns;
  std::istringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream cells(line);
    std::size_t k = 0;
    for (std::string cell; std::getline(cells, cell, ','); ++k) {
      if (k >= names.size()) throw InputError("malformed '" + path + "': more cells than header names");
      try {
        columns[names[k]].push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw InputError("malformed '" + path + "': cell '" + cell + "' is not a number");
      }
    }
  }
  return columns;
}

std::optional<double> LastValue(const CsvColumns& columns, const std::string& name) {
  const auto it = columns.find(name);
  if (it == columns.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

}  // namespace sratrl::experiments
