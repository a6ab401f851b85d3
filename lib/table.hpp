// Plain-text tables for terminal reports.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace mice {

/// A table of strings printed with aligned columns: text left, numbers right.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) : header_(std::move(header)) {}

  /// Appends a row; it must have as many cells as the header.
  void add_row(std::vector<std::string> row);

  /// Prints header, a rule, and the rows.
  void print(std::ostream& out) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// Formats a double with `digits` significant digits (%.{digits}g).
std::string fmt_g(double value, int digits = 6);

}  // namespace mice
