#include "screwprop/report/table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace screwprop {

std::string Table::markdown() const {
  auto line = [](const std::vector<std::string>& cells) {
    std::string out = "|";
    for (const auto& c : cells) {
      std::string cell;
      for (char ch : c) cell += ch == '|' ? std::string("\\|") : std::string(1, ch);
      out += " " + cell + " |";
    }
    return out + "\n";
  };
  std::string out = line(header_) + "|";
  for (std::size_t i = 0; i < header_.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : rows_) out += line(r);
  return out;
}

std::string Table::str() const {
  std::vector<std::size_t> width(header_.size(), 0);
  auto widen = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) width[i] = std::max(width[i], row[i].size());
  };
  widen(header_);
  for (const auto& r : rows_) widen(r);
  std::string out;
  auto line = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < width.size(); ++i) {
      const std::string cell = i < row.size() ? row[i] : "";
      if (i == 0)
        out += fmt::format("{:<{}}", cell, width[i]);
      else if (align_ == Align::text)
        out += fmt::format("  {:<{}}", cell, width[i]);
      else
        out += fmt::format("  {:>{}}", cell, width[i]);
    }
    out += "\n";
  };
  line(header_);
  std::size_t total = 0;
  for (auto w : width) total += w + 2;
  out += std::string(total - 2, '-') + "\n";
  for (const auto& r : rows_) line(r);
  if (align_ == Align::text) {  // no trailing blanks from left-aligned last columns
    std::string trimmed;
    std::size_t start = 0;
    while (start < out.size()) {
      std::size_t end = out.find('\n', start);
      std::string row = out.substr(start, end - start);
      row.erase(row.find_last_not_of(' ') + 1);
      trimmed += row + "\n";
      start = end + 1;
    }
    return trimmed;
  }
  return out;
}

std::string num(double x, int digits) {
  if (std::isnan(x)) return "-";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", x, digits);
}

}  // namespace screwprop
