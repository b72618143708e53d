// The simulator's CSV (docs/simulation-output.md) read back for comparisons: the header and
// the rows as numbers.
#pragma once

#include <string>
#include <vector>

namespace mbgen::testing {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  /// The index of a column, -1 if there is none.
  int column(const std::string& name) const;
};

CsvTable parse_csv_table(const std::string& text);

/// The largest |a - b| over every cell of the columns the tables share by position, and
/// HUGE_VAL when their headers or row counts differ.
double max_cell_difference(const CsvTable& a, const CsvTable& b);

}  // namespace mbgen::testing
