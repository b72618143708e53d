#include "support/csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace mbgen::testing {

int CsvTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return static_cast<int>(c);
  return -1;
}

CsvTable parse_csv_table(const std::string& text) {
  CsvTable table;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    std::string cell;
    while (std::getline(cells_in, cell, ',')) cells.push_back(cell);
    if (first) {
      table.header = cells;
      first = false;
      continue;
    }
    std::vector<double> row;
    for (const std::string& x : cells) row.push_back(std::strtod(x.c_str(), nullptr));
    table.rows.push_back(row);
  }
  return table;
}

double max_cell_difference(const CsvTable& a, const CsvTable& b) {
  if (a.header != b.header || a.rows.size() != b.rows.size()) return HUGE_VAL;
  double worst = 0.0;
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    if (a.rows[k].size() != b.rows[k].size()) return HUGE_VAL;
    for (std::size_t c = 0; c < a.rows[k].size(); ++c) {
      const double d = std::abs(a.rows[k][c] - b.rows[k][c]);
      if (!(d <= worst)) worst = d;   // NaN propagates
    }
  }
  return worst;
}

}  // namespace mbgen::testing
