#include "screwprop/config/errors.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace screwprop {

namespace {
std::string where(const std::string& file, int line) {
  if (line > 0) return fmt::format("{}:{}", file, line);
  return file;
}
}  // namespace

ConfigError::ConfigError(std::string file, std::string key, int line, const std::string& message)
    : std::runtime_error(key.empty() ? fmt::format("{}: {}", where(file, line), message)
                                     : fmt::format("{}: {}: {}", where(file, line), key, message)),
      file_(std::move(file)),
      key_(std::move(key)),
      line_(line) {}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  // Levenshtein distance; a candidate within a third of the word's length (at least 2) is "close".
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
        diag = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string unknown_message(const std::string& what, const std::string& word,
                            const std::vector<std::string>& candidates, const std::string& prefix) {
  const std::string guess = closest_match(word, candidates);
  return guess.empty() ? what : fmt::format("{}; did you mean '{}{}'?", what, prefix, guess);
}

}  // namespace screwprop
