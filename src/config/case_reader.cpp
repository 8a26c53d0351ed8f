#include "segmix/config/case_reader.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

namespace segmix::config {

InputError::InputError(std::string source, std::string key, std::string reason)
    : std::runtime_error(key.empty() ? fmt::format("{}: {}", source, reason)
                                     : fmt::format("{}: {}: {}", source, key, reason)),
      source_(std::move(source)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

std::string format_value(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : fmt::format("{}", v);
}

std::string echo(std::string_view text) {
  std::string out;
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown == kMaxEchoed) {
      return out + fmt::format("... ({} characters)", text.size());
    }
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += ch;
    }
    ++shown;
  }
  return out;
}

namespace {

std::pair<std::string, std::string> split_key(std::string_view key) {
  const auto dot = key.find('.');
  if (dot == std::string_view::npos) return {std::string(key), std::string()};
  return {std::string(key.substr(0, dot)), std::string(key.substr(dot + 1))};
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date or time";
  }
}

std::string quote(const toml::node& n) {
  std::ostringstream os;
  if (const auto* s = n.as_string()) {
    os << '"' << echo(s->get()) << '"';
  } else if (const auto* d = n.as_floating_point()) {
    os << format_value(d->get());
  } else {
    n.visit([&](const auto& v) { os << v; });
    return echo(os.str());  // an array or table may be long
  }
  return os.str();
}

}  // namespace

struct CaseReader::Impl {
  std::string source;
  std::filesystem::path base_dir;
  toml::table table;
  toml::table resolved;
  std::set<std::string> read_keys;
  std::set<std::string> overridden;
  std::set<std::string> ignored_sections;

  const toml::node* find(std::string_view key) const {
    auto [section, name] = split_key(key);
    const auto* sec = table.get_as<toml::table>(section);
    return sec ? sec->get(name) : nullptr;
  }

  void record(std::string_view key, const toml::node& value) {
    const auto [section, key_name] = split_key(key);
    const std::string& name = key_name;  // a plain reference: lambdas may capture it (C++17)
    read_keys.insert(std::string(key));
    auto* sec = resolved.get_as<toml::table>(section);
    if (!sec) sec = resolved.insert_or_assign(section, toml::table{}).first->second.as_table();
    value.visit([&](const auto& v) { sec->insert_or_assign(name, v); });
  }

  [[noreturn]] void fail(std::string_view key, std::string_view reason) const {
    std::string where = echo(key);  // an unknown key is the user's text
    if (overridden.count(where)) where += " (from --set)";
    throw InputError(source, where, std::string(reason));
  }

  [[noreturn]] void wrong_type(std::string_view key, const toml::node& n,
                               std::string_view wanted) const {
    fail(key, fmt::format("expected {}, got {} {}", wanted, type_name(n), quote(n)));
  }

  void apply_override(const std::string& assignment) {
    const auto eq = assignment.find('=');
    const std::string key = assignment.substr(0, eq);
    const auto [section, key_name] = split_key(key);
    const std::string& name = key_name;  // a plain reference: lambdas may capture it (C++17)
    if (eq == std::string::npos || section.empty() || name.empty() ||
        name.find('.') != std::string::npos) {
      throw InputError("--set", echo(assignment), "expected SECTION.KEY=VALUE");
    }
    const std::string text = assignment.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
      parsed = toml::table{};
      parsed.insert("v", text);  // bare word: a string (e.g. --set model.pressure=local)
    }
    auto* sec = table.get_as<toml::table>(section);
    if (!sec) {
      if (table.contains(section))
        throw InputError("--set", echo(key), "is not inside a [section]");
      sec = table.insert_or_assign(section, toml::table{}).first->second.as_table();
    }
    parsed["v"].node()->visit([&](const auto& v) { sec->insert_or_assign(name, v); });
    overridden.insert(key);
    // Keys that are alternatives of each other (the same quantity in Pa or in multiples of
    // rho_B g h): an override of one replaces the file's other, so --set flow.overburden=100
    // works on a case written with flow.overburden_lithostatic. Two overrides still clash.
    static const std::pair<std::string_view, std::string_view> kAlternatives[] = {
        {"overburden", "overburden_lithostatic"}, {"p_crit", "p_crit_lithostatic"}};
    for (auto [first, second] : kAlternatives) {
      const std::string_view other = name == first ? second : name == second ? first : "";
      const std::string other_key = section + "." + std::string(other);
      if (!other.empty() && !overridden.count(other_key)) sec->erase(other);
    }
  }
};

CaseReader::CaseReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CaseReader::CaseReader(CaseReader&&) noexcept = default;
CaseReader& CaseReader::operator=(CaseReader&&) noexcept = default;
CaseReader::~CaseReader() = default;

CaseReader CaseReader::from_string(std::string_view toml_text, std::string source_name,
                                   std::span<const std::string> overrides) {
  auto impl = std::make_unique<Impl>();
  impl->source = std::move(source_name);
  impl->base_dir = std::filesystem::current_path();
  try {
    impl->table = toml::parse(toml_text, impl->source);
  } catch (const toml::parse_error& e) {
    throw InputError(impl->source, "",
                     fmt::format("malformed TOML at line {}, column {}: {}", e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (const auto& o : overrides) impl->apply_override(o);
  return CaseReader(std::move(impl));
}

CaseReader CaseReader::from_file(const std::filesystem::path& path,
                                 std::span<const std::string> overrides) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path.string(), "", "no such case file (or not a regular file)");
  }
  auto impl = std::make_unique<Impl>();
  impl->source = path.string();
  impl->base_dir = std::filesystem::absolute(path).parent_path();
  try {
    impl->table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(impl->source, "",
                     fmt::format("malformed TOML at line {}, column {}: {}", e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (const auto& o : overrides) impl->apply_override(o);
  return CaseReader(std::move(impl));
}

const std::string& CaseReader::source() const { return impl_->source; }
const std::filesystem::path& CaseReader::base_directory() const { return impl_->base_dir; }
bool CaseReader::has(std::string_view key) const { return impl_->find(key) != nullptr; }

std::optional<double> CaseReader::optional_double(std::string_view key) {
  impl_->read_keys.insert(std::string(key));
  const auto* n = impl_->find(key);
  if (!n) return std::nullopt;
  double v = 0.0;
  if (const auto* f = n->as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    impl_->wrong_type(key, *n, "a number");
  }
  if (!std::isfinite(v)) impl_->fail(key, fmt::format("must be finite, got {}", v));
  impl_->record(key, toml::value<double>(v));
  return v;
}

double CaseReader::require_double(std::string_view key) {
  if (auto v = optional_double(key)) return *v;
  impl_->fail(key, "required key is missing");
}

double CaseReader::get_double(std::string_view key, double fallback) {
  if (auto v = optional_double(key)) return *v;
  impl_->record(key, toml::value<double>(fallback));
  return fallback;
}

std::optional<long> CaseReader::optional_int(std::string_view key) {
  impl_->read_keys.insert(std::string(key));
  const auto* n = impl_->find(key);
  if (!n) return std::nullopt;
  const auto* i = n->as_integer();
  if (!i) impl_->wrong_type(key, *n, "an integer");
  impl_->record(key, *i);
  return static_cast<long>(i->get());
}

long CaseReader::require_int(std::string_view key) {
  if (auto v = optional_int(key)) return *v;
  impl_->fail(key, "required key is missing");
}

long CaseReader::get_int(std::string_view key, long fallback) {
  if (auto v = optional_int(key)) return *v;
  impl_->record(key, toml::value<int64_t>(fallback));
  return fallback;
}

std::optional<std::string> CaseReader::optional_string(std::string_view key) {
  impl_->read_keys.insert(std::string(key));
  const auto* n = impl_->find(key);
  if (!n) return std::nullopt;
  const auto* s = n->as_string();
  if (!s) impl_->wrong_type(key, *n, "a string");
  impl_->record(key, *s);
  return s->get();
}

std::string CaseReader::require_string(std::string_view key) {
  if (auto v = optional_string(key)) return *v;
  impl_->fail(key, "required key is missing");
}

std::string CaseReader::get_string(std::string_view key, std::string fallback) {
  if (auto v = optional_string(key)) return *v;
  impl_->record(key, toml::value<std::string>(fallback));
  return fallback;
}

bool CaseReader::get_bool(std::string_view key, bool fallback) {
  impl_->read_keys.insert(std::string(key));
  const auto* n = impl_->find(key);
  if (!n) {
    impl_->record(key, toml::value<bool>(fallback));
    return fallback;
  }
  const auto* b = n->as_boolean();
  if (!b) impl_->wrong_type(key, *n, "a boolean (true or false)");
  impl_->record(key, *b);
  return b->get();
}

std::size_t CaseReader::get_choice(std::string_view key, std::span<const std::string_view> names,
                                   std::string_view fallback) {
  const std::string value = get_string(key, std::string(fallback));
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == value) return i;
  }
  std::string accepted;
  for (std::size_t i = 0; i < names.size(); ++i) {
    accepted += fmt::format("{}\"{}\"", i ? (i + 1 == names.size() ? " or " : ", ") : "", names[i]);
  }
  impl_->fail(key, fmt::format("\"{}\" is not one of {}", echo(value), accepted));
}

void CaseReader::fail(std::string_view key, std::string_view reason) const {
  impl_->fail(key, reason);
}

void CaseReader::ignore_section(std::string_view section) {
  impl_->ignored_sections.insert(std::string(section));
}

void CaseReader::finish() const {
  for (const auto& [section_key, node] : impl_->table) {
    const std::string section(section_key.str());
    const auto* sec = node.as_table();
    // An ignored section is another command's [section]; `dem = 1` is not one.
    if (!sec) {
      throw InputError(impl_->source, echo(section),
                       impl_->ignored_sections.count(section)
                           ? fmt::format("must be a [{}] section, got {} {}", section,
                                         type_name(node), quote(node))
                           : std::string("unknown top-level key (every setting belongs in a "
                                         "[section])"));
    }
    if (impl_->ignored_sections.count(section)) continue;
    for (const auto& [k, v] : *sec) {
      const std::string key = section + "." + std::string(k.str());
      if (!impl_->read_keys.count(key)) impl_->fail(key, "unknown key");
    }
  }
}

std::string CaseReader::resolved_toml() const {
  toml::table out = impl_->resolved;
  for (const auto& s : impl_->ignored_sections) {
    if (const auto* sec = impl_->table.get_as<toml::table>(s)) out.insert_or_assign(s, *sec);
  }
  std::ostringstream os;
  os << out;
  return os.str();
}

std::string CaseReader::resolved_json() const {
  toml::table out = impl_->resolved;
  for (const auto& s : impl_->ignored_sections) {
    if (const auto* sec = impl_->table.get_as<toml::table>(s)) out.insert_or_assign(s, *sec);
  }
  std::ostringstream os;
  os << toml::json_formatter{out};
  return os.str();
}

std::string CaseReader::resolved_section_toml(std::string_view section) const {
  toml::table out;
  if (const auto* sec = impl_->resolved.get_as<toml::table>(section))
    out.insert_or_assign(section, *sec);
  std::ostringstream os;
  os << out;
  return os.str();
}

}  // namespace segmix::config
