#pragma once
// CaseReader: strict, typed access to a TOML case file plus command-line overrides.
//
// Every component reads its own keys through the typed getters below; each getter records the
// effective value (including defaults) so the fully resolved case can be stored with the output,
// and marks the key as known. finish() then rejects any key nobody read (a typo is an error, not
// a silently ignored setting). All failures throw InputError naming the file, the key and why.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "segmix/config/input_error.hpp"

namespace segmix::config {

class CaseReader {
 public:
  /// Parse `path`; then apply overrides of the form "section.key=value" (value parsed as TOML,
  /// bare words taken as strings). Throws InputError on a missing or malformed file.
  static CaseReader from_file(const std::filesystem::path& path,
                              std::span<const std::string> overrides = {});
  /// Same, from TOML text; `source_name` is what messages call it.
  static CaseReader from_string(std::string_view toml_text, std::string source_name,
                                std::span<const std::string> overrides = {});

  CaseReader(CaseReader&&) noexcept;
  CaseReader& operator=(CaseReader&&) noexcept;
  ~CaseReader();

  /// Name used in messages: the file path as given, or the built-in case's name.
  const std::string& source() const;
  /// Directory relative paths in the case are resolved against (the case file's folder).
  const std::filesystem::path& base_directory() const;

  bool has(std::string_view key) const;

  double require_double(std::string_view key);
  double get_double(std::string_view key, double fallback);
  std::optional<double> optional_double(std::string_view key);

  long require_int(std::string_view key);
  long get_int(std::string_view key, long fallback);
  std::optional<long> optional_int(std::string_view key);

  std::string require_string(std::string_view key);
  std::string get_string(std::string_view key, std::string fallback);
  std::optional<std::string> optional_string(std::string_view key);

  bool get_bool(std::string_view key, bool fallback);

  /// A named choice: the string value must be one of `names` (exact match); returns its index.
  /// The message lists the accepted names. STYLE: enums parsed from strings, never integers.
  std::size_t get_choice(std::string_view key, std::span<const std::string_view> names,
                         std::string_view fallback);

  /// Throw InputError for `key` with `reason` (the value is quoted automatically when present).
  [[noreturn]] void fail(std::string_view key, std::string_view reason) const;

  /// Sections the current command does not interpret (e.g. [dem] for the continuum solver):
  /// finish() will not reject their keys. Their own command validates them.
  void ignore_section(std::string_view section);

  /// Reject the first key (or section) that no getter read and no ignore_section() covers.
  void finish() const;

  /// The resolved case as TOML text: every key read, with its effective value (defaults
  /// included), plus the ignored sections verbatim. Stored as an attribute of every output.
  std::string resolved_toml() const;
  /// The same, as a JSON object string.
  std::string resolved_json() const;
  /// The resolved TOML of one section alone (e.g. "[dem]" with its defaults).
  std::string resolved_section_toml(std::string_view section) const;

 private:
  struct Impl;
  explicit CaseReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Render a double the way messages quote it (shortest round-trip form).
std::string format_value(double v);

/// A user's text as a message quotes it: control characters escaped (\n, \t, \xNN: a message
/// stays one line) and, beyond kMaxEchoed characters, cut with its length ("abc... (1000000
/// characters)"): a 1 MB value gives a short message, not a 1 MB one.
std::string echo(std::string_view text);
inline constexpr std::size_t kMaxEchoed = 80;

}  // namespace segmix::config
