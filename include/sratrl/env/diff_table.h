// The largest difference per field between a reference recording and a replay, with where it occurred: what
// `compare-highway-env` prints for highway-v0's and the family's reference files alike.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <string>

#include "sratrl/env/episode_json.h"

namespace sratrl::env {

class DiffTable {
 public:
  /// Where the next values come from (step or frame, vehicle or element index).
  void SetContext(std::string context) { context_ = std::move(context); }
  void Add(const std::string& field, double expected, double actual, int index = -1) {
    FieldDiff& d = diffs_[field];
    d.field = field;
    const double diff = (std::isnan(expected) != std::isnan(actual)) ? INFINITY
                        : std::isnan(expected)                       ? 0.0
                                                                     : std::abs(expected - actual);
    if (diff > d.max_abs_diff) {
      d.max_abs_diff = diff;
      d.where = fmt::format("{} [{}]: expected {:.17g}, got {:.17g}", context_, index, expected, actual);
    }
    ++d.count;
  }
  void AddBool(const std::string& field, bool expected, bool actual, int index = -1) {
    Add(field, expected ? 1.0 : 0.0, actual ? 1.0 : 0.0, index);
  }
  CaseComparison Finish(std::string mode) const {
    CaseComparison c;
    c.mode = std::move(mode);
    for (const auto& [name, d] : diffs_) {
      c.fields.push_back(d);
      c.max_abs_diff = std::max(c.max_abs_diff, d.max_abs_diff);
    }
    return c;
  }

 private:
  std::map<std::string, FieldDiff> diffs_;
  std::string context_;
};

}  // namespace sratrl::env
