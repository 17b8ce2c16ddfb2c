// The numeric CSV files of a run directory (metrics.csv, timing.csv), read by column name: one reader for the
// report, reproduce's progress and `bound`'s final threshold.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sratrl::experiments {

using CsvColumns = std::map<std::string, std::vector<double>>;

/// Every column of a numeric CSV file with a header line (blank lines skipped; an empty file has no columns);
/// InputError naming the file (and line) for a missing file, a cell that is not (wholly) a number, or a row with
/// more or fewer cells than the header has names. CRLF line ends are read as LF.
[[nodiscard]] CsvColumns ReadCsvColumns(const std::string& path);

/// The last value of column `name`; nullopt when the file has no such column or no rows.
[[nodiscard]] std::optional<double> LastValue(const CsvColumns& columns, const std::string& name);

}  // namespace sratrl::experiments
