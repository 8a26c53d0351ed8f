#pragma once
// InputError: the one exception type for bad user input (case files, --set overrides, profile
// files). The CLI turns it into a single message "<source>: <key>: <reason>" and exit status 2.

#include <stdexcept>
#include <string>

namespace segmix::config {

/// Exit status for bad input, shared by every subcommand.
inline constexpr int kExitBadInput = 2;

class InputError : public std::runtime_error {
 public:
  /// source: the file (or "--set", "<built-in default case>"); key: "section.key" or empty when
  /// the whole file is at fault (a parse error); reason: why the value is rejected.
  InputError(std::string source, std::string key, std::string reason);

  const std::string& source() const noexcept { return source_; }
  const std::string& key() const noexcept { return key_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string source_;
  std::string key_;
  std::string reason_;
};

}  // namespace segmix::config
