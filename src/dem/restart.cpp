#include "segmix/dem/restart.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <iterator>
#include <map>
#include <sstream>

#include "segmix/config/case_reader.hpp"
#include "segmix/config/input_error.hpp"

namespace segmix::dem {

namespace {

constexpr RestartKey kRestartKeys[] = {
    {"run.t_end", "a longer run continues shearing (not shorter than the time already sheared)"},
    {"run.output_interval", "the output windows after the restart average over the new interval"},
    {"dem.checkpoint", "where checkpoints go"},
    {"dem.checkpoint_interval", "how often checkpoints are written"},
    {"dem.threads", "the trajectory is bitwise the same for any thread count"},
    {"dem.type_map", "read only by the dump readers (docs/scale.md), not by the run"},
};

// "section.key" -> the value as TOML writes it, for every value of the resolved case.
void flatten(const toml::table& t, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string name =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      flatten(*sub, name, out);
      continue;
    }
    if (const auto* x = v.as_floating_point()) {
      out[name] = config::format_value(x->get());  // 0.3, not 0.29999999999999999
      continue;
    }
    std::ostringstream os;
    v.visit([&](const auto& node) { os << node; });
    out[name] = os.str();
  }
}

std::map<std::string, std::string> flat(const std::string& toml_text) {
  std::map<std::string, std::string> out;
  flatten(toml::parse(toml_text), "", out);
  return out;
}

bool may_change(const std::string& key) {
  for (const auto& k : kRestartKeys)
    if (k.name == key) return true;
  return false;
}

}  // namespace

std::span<const RestartKey> restart_keys() { return kRestartKeys; }

void check_restart_case(const std::string& saved, const std::string& now,
                        const std::string& option) {
  const auto before = flat(saved), after = flat(now);
  std::map<std::string, std::pair<std::string, std::string>> differ;
  for (const auto& [k, v] : after) {
    const auto it = before.find(k);
    if (it == before.end() || it->second != v)
      differ[k] = {it == before.end() ? "" : it->second, v};
  }
  for (const auto& [k, v] : before)
    if (!after.count(k)) differ[k] = {v, ""};
  std::string allowed;
  for (std::size_t i = 0; i < std::size(kRestartKeys); ++i)
    allowed += fmt::format("{}{}",
                           i == 0                             ? ""
                           : i + 1 == std::size(kRestartKeys) ? " and "
                                                              : ", ",
                           kRestartKeys[i].name);
  for (const auto& [k, values] : differ) {
    if (may_change(k)) continue;
    auto shown = [](const std::string& v) { return v.empty() ? std::string("(not set)") : v; };
    throw config::InputError(
        option, k,
        fmt::format("= {} differs from the checkpoint's {}; a restart continues its particles, so "
                    "only {} may change",
                    shown(values.second), shown(values.first), allowed));
  }
}

}  // namespace segmix::dem
