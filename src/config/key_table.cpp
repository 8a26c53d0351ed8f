#include "segmix/config/key_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string_view>

namespace segmix::config {

const KeySpec& KeyTable::operator[](std::string_view name) const {
  for (const auto& k : keys)
    if (k.name == name) return k;
  throw std::logic_error(fmt::format("key table {}: no key {}", component, name));
}

namespace {

std::string bound_text(double v) { return format_value(v); }

// The bound as a phrase: "positive", ">= 0", "in (0, 1)", ... `message` selects the wording of
// an error ("must be positive"), otherwise the docs' short form ("> 0").
std::string describe(const Bounds& b, bool message) {
  const bool has_lo = std::isfinite(b.lo), has_hi = std::isfinite(b.hi);
  if (has_lo && has_hi) {
    return fmt::format("{}{}{}, {}{}", message ? "lie in " : "in ", b.lo_closed ? '[' : '(',
                       bound_text(b.lo), bound_text(b.hi), b.hi_closed ? ']' : ')');
  }
  if (has_lo) {
    if (b.lo == 0.0 && !b.lo_closed) return message ? "be positive" : "> 0";
    if (b.lo == 0.0) return message ? "be >= 0" : ">= 0";
    if (b.lo_closed) return fmt::format("{}{}", message ? "be at least " : ">= ", bound_text(b.lo));
    return fmt::format("{}{}", message ? "exceed " : "> ", bound_text(b.lo));
  }
  if (has_hi) return fmt::format("{}{} {}", message ? "be " : "", b.hi_closed ? "<=" : "<", b.hi);
  return "";
}

bool has_bounds(const Bounds& b) { return std::isfinite(b.lo) || std::isfinite(b.hi); }

// "a", "b" or "c"; in markdown each name as code.
std::string quoted_choices(const KeySpec& k, bool markdown) {
  std::string s;
  for (std::size_t i = 0; i < k.choices.size(); ++i) {
    const std::string_view sep = i ? (i + 1 == k.choices.size() ? " or " : ", ") : "";
    s += markdown ? fmt::format("{}`\"{}\"`", sep, k.choices[i])
                  : fmt::format("{}\"{}\"", sep, k.choices[i]);
  }
  return s;
}

}  // namespace

void check_bounds(const CaseReader& r, const KeySpec& spec, double v) {
  if (!has_bounds(spec.bounds) || spec.bounds.contains(v)) return;
  r.fail(spec.name, fmt::format("must {}, got {}{}{}", describe(spec.bounds, true), format_value(v),
                                spec.bounds_note.empty() ? "" : " ", spec.bounds_note));
}

double read_real(CaseReader& r, const KeySpec& spec) {
  return read_real(r, spec, spec.real_default);
}

double read_real(CaseReader& r, const KeySpec& spec, double fallback) {
  const double v = spec.presence == Presence::Required ? r.require_double(spec.name)
                                                       : r.get_double(spec.name, fallback);
  check_bounds(r, spec, v);
  return v;
}

std::optional<double> read_optional_real(CaseReader& r, const KeySpec& spec) {
  const auto v = r.optional_double(spec.name);
  if (v) check_bounds(r, spec, *v);
  return v;
}

long read_int(CaseReader& r, const KeySpec& spec) {
  const long v = spec.presence == Presence::Required ? r.require_int(spec.name)
                                                     : r.get_int(spec.name, spec.int_default);
  check_bounds(r, spec, static_cast<double>(v));
  return v;
}

std::optional<long> read_optional_int(CaseReader& r, const KeySpec& spec) {
  const auto v = r.optional_int(spec.name);
  if (v) check_bounds(r, spec, static_cast<double>(*v));
  return v;
}

bool read_bool(CaseReader& r, const KeySpec& spec) {
  return r.get_bool(spec.name, spec.bool_default);
}

std::string read_string(CaseReader& r, const KeySpec& spec) {
  return spec.presence == Presence::Required
             ? r.require_string(spec.name)
             : r.get_string(spec.name, std::string(spec.text_default));
}

std::filesystem::path read_path(CaseReader& r, const KeySpec& spec) {
  const std::filesystem::path p(read_string(r, spec));
  return p.empty() || p.is_absolute() ? p : r.base_directory() / p;
}

std::size_t read_choice(CaseReader& r, const KeySpec& spec) {
  if (spec.presence == Presence::Required && !r.has(spec.name))
    r.fail(spec.name, "required key is missing");
  return r.get_choice(spec.name, spec.choices, spec.text_default);
}

void reject_keys(const CaseReader& r, const KeyTable& table, std::string_view reason) {
  for (const auto& k : table.keys)
    if (r.has(k.name)) r.fail(k.name, reason);
}

namespace {

std::string_view type_name(KeyType t) {
  switch (t) {
    case KeyType::Real:
      return "real";
    case KeyType::Integer:
      return "integer";
    case KeyType::Boolean:
      return "boolean";
    case KeyType::String:
      return "string";
    case KeyType::Choice:
      return "choice";
    case KeyType::Path:
      return "path";
  }
  return "?";
}

std::string default_text(const KeySpec& k, bool markdown) {
  if (!k.default_note.empty()) return std::string(k.default_note);
  if (k.presence == Presence::Required) return "required";
  if (k.presence == Presence::Optional) return "absent";
  switch (k.type) {
    case KeyType::Real:
      return format_value(k.real_default);
    case KeyType::Integer:
      return std::to_string(k.int_default);
    case KeyType::Boolean:
      return k.bool_default ? "true" : "false";
    case KeyType::String:
    case KeyType::Path:
    case KeyType::Choice:
      return markdown ? fmt::format("`\"{}\"`", k.text_default)
                      : fmt::format("\"{}\"", k.text_default);
  }
  return "";
}

// Constraint column: bounds with their reason, the accepted names of a choice, the cross-key
// rule; joined by "; ".
std::string constraint_text(const KeySpec& k, bool markdown) {
  std::string s;
  auto add = [&](std::string_view part) {
    if (part.empty()) return;
    if (!s.empty()) s += "; ";
    s += part;
  };
  if (has_bounds(k.bounds)) {
    add(describe(k.bounds, false));
    if (!k.bounds_note.empty()) s += fmt::format(" {}", k.bounds_note);
  }
  if (k.type == KeyType::Choice) add(quoted_choices(k, markdown));
  add(k.rule);
  return s.empty() ? "-" : s;
}

std::string meaning_text(const KeySpec& k) {
  return k.when.empty() ? std::string(k.help) : fmt::format("{} ({})", k.help, k.when);
}

// Markdown table cells: a '|' would end the cell.
std::string cell(std::string_view s) {
  std::string out;
  for (char ch : s) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

}  // namespace

std::string markdown(const KeyTable& table) {
  std::string s = fmt::format("## {}\n\n{}\n\n", table.title, table.intro);
  s += "| key | type | unit | default | constraint | meaning |\n";
  s += "| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& k : table.keys) {
    s += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.name, type_name(k.type), cell(k.unit),
                     cell(default_text(k, true)), cell(constraint_text(k, true)),
                     cell(meaning_text(k)));
  }
  return s;
}

std::string plain_text(const KeyTable& table) {
  std::string s = fmt::format("{}\n", table.title);
  for (const auto& k : table.keys) {
    s += fmt::format("  {:<30} {:<8} {:<10} default {}\n", k.name, type_name(k.type), k.unit,
                     default_text(k, false));
    s += fmt::format("  {:<30} {}; {}\n", "", meaning_text(k), constraint_text(k, false));
  }
  return s;
}

}  // namespace segmix::config
