#pragma once
// Key tables: every case key is declared once, with its type, unit, default, constraint and
// help text. The readers below apply the default and the bounds (with the messages the case
// reader documents in docs/cases.md), the CaseReader records the effective value for the
// resolved case stored in every output, and `segmix keys` prints docs/cases.md from the same
// tables (a CTest fails when the file drifts).
//
// config/ holds this machinery and the shared tables (case.hpp); each component declares its
// own table beside its parameters (numerics2d/case_2d.hpp, dem/params.hpp). Rules that relate
// two keys (d_L > d_S, exactly one overburden key) stay in the component's parse function; the
// table states them in `rule` for the docs.

#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "segmix/config/case_reader.hpp"

namespace segmix::config {

enum class KeyType { Real, Integer, Boolean, String, Choice, Path };

/// Required: no default, missing is an error. Defaulted: the default applies when absent.
/// Optional: absent means "not set" (std::optional in the parameter struct).
enum class Presence { Required, Defaulted, Optional };

/// An interval check lo (<|<=) v (<|<=) hi; the infinities mean "no bound".
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_closed = false;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_closed = false;

  bool contains(double v) const {
    return (lo_closed ? v >= lo : v > lo) && (hi_closed ? v <= hi : v < hi);
  }
};
inline constexpr Bounds kPositive{0.0, false};
inline constexpr Bounds kNonNegative{0.0, true};
inline constexpr Bounds at_least(double lo) { return {lo, true}; }
inline constexpr Bounds interval(double lo, bool lo_closed, double hi, bool hi_closed) {
  return {lo, lo_closed, hi, hi_closed};
}

/// One case key. Only the fields of its type are meaningful (e.g. real_default for Real).
struct KeySpec {
  std::string_view name{};  // "section.key"
  KeyType type = KeyType::Real;
  std::string_view unit = "-";  // SI unit, "-" for dimensionless
  Presence presence = Presence::Defaulted;
  double real_default = 0.0;
  long int_default = 0;
  bool bool_default = false;
  std::string_view text_default{};              // String / Choice default
  std::span<const std::string_view> choices{};  // accepted names of a Choice, in enum order
  Bounds bounds{};                              // checked by the readers (Real, Integer)
  std::string_view bounds_note{};  // why, appended to the message and the docs ("(units of d_bar)")
  std::string_view rule{};         // docs only: a rule the parse function checks across keys
  std::string_view when{};         // docs only: when the key applies ("size mixtures", ...)
  std::string_view default_note{};  // docs only: replaces the rendered default ("l/2", ...)
  std::string_view help{};          // what it means
};

/// The keys of one component, in the order the docs list them.
struct KeyTable {
  std::string_view component;  // "shared", "2d", "dem": the argument of `segmix keys`
  std::string_view title;      // docs heading
  std::string_view intro;      // one paragraph under the heading
  std::span<const KeySpec> keys;

  /// The key called `name`; throws std::logic_error if the table has none (a programming error).
  const KeySpec& operator[](std::string_view name) const;
};

// Readers: read `spec.name` through the CaseReader (so it is recorded in the resolved case),
// apply the default of a Defaulted key, and check its bounds. All failures throw InputError.
double read_real(CaseReader& r, const KeySpec& spec);
/// A Defaulted real whose default depends on other keys (e.g. the patch centre l/2).
double read_real(CaseReader& r, const KeySpec& spec, double fallback);
std::optional<double> read_optional_real(CaseReader& r, const KeySpec& spec);
long read_int(CaseReader& r, const KeySpec& spec);
std::optional<long> read_optional_int(CaseReader& r, const KeySpec& spec);
bool read_bool(CaseReader& r, const KeySpec& spec);
std::string read_string(CaseReader& r, const KeySpec& spec);
/// A Path key: relative paths are taken from the case file's folder.
std::filesystem::path read_path(CaseReader& r, const KeySpec& spec);
/// A Choice key: the index of its value in spec.choices.
std::size_t read_choice(CaseReader& r, const KeySpec& spec);
template <typename Enum>
Enum read_enum(CaseReader& r, const KeySpec& spec) {
  return static_cast<Enum>(read_choice(r, spec));
}
/// Fail unless spec.bounds contains v ("must be positive, got 0", "must lie in (0, 1), got 2").
void check_bounds(const CaseReader& r, const KeySpec& spec, double v);

/// Fail for the first key of `table` present in the case; `reason` says when the key is used
/// (e.g. "is only used with numerics.dimension = 2"). For a component that does not run.
void reject_keys(const CaseReader& r, const KeyTable& table, std::string_view reason);

/// The table as a markdown section (heading, intro, one row per key), as docs/cases.md has it.
std::string markdown(const KeyTable& table);
/// The table as plain text for a terminal (`segmix keys`).
std::string plain_text(const KeyTable& table);

}  // namespace segmix::config
