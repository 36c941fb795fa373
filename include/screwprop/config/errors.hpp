#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace screwprop {

/// Bad input: names the file, the key and the line (0 when the value came from the command line).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string key, int line, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  std::string file_, key_;
  int line_;
};

/// The closest of `candidates` to `word`, or "" when none is close (for "did you mean ...?").
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

/// `what` ("unknown key"), and "; did you mean '<prefix><closest>'?" when one of `candidates` is close: the
/// one message of every unknown name.
std::string unknown_message(const std::string& what, const std::string& word,
                            const std::vector<std::string>& candidates, const std::string& prefix = "");

}  // namespace screwprop
