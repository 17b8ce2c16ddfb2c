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
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::istringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell);
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto where = [&] { return "malformed '" + path + "' line " + std::to_string(number) + ": "; };
    std::istringstream cells(line);
    std::size_t k = 0;
    for (std::string cell; std::getline(cells, cell, ','); ++k) {
      if (k >= names.size()) throw InputError(where() + "more cells than the header's " + std::to_string(names.size()));
      std::size_t used = 0;
      double value = 0;
      try {
        value = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cell.size()) throw InputError(where() + "cell '" + cell + "' is not a number");
      columns[names[k]].push_back(value);
    }
    // A short row would shift every later value of its columns against the other columns' rows.
    if (k < names.size()) {
      throw InputError(where() + std::to_string(k) + " cells, the header has " + std::to_string(names.size()));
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
