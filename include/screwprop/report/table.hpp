#pragma once
// Aligned text tables for the terminal (the CLI's human-readable output).
#include <string>
#include <vector>

namespace screwprop {

/// A text table with a header row; numeric tables right-align all columns but the first, text tables
/// left-align every column.
class Table {
 public:
  enum class Align { numbers, text };
  explicit Table(std::vector<std::string> header, Align align = Align::numbers)
      : header_(std::move(header)), align_(align) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string str() const;
  /// The same table in Markdown (`|`-separated, a `---` row under the header; `|` in a cell escaped).
  std::string markdown() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  Align align_;
};

/// "%.6g" of a number, "inf"/"-" where it has no value.
std::string num(double x, int digits = 6);

}  // namespace screwprop
