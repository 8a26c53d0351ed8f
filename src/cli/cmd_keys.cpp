// segmix keys: print the case keys of every component from their key tables (config/
// key_table.hpp), as text or as the markdown of docs/cases.md.
//
//   segmix keys [COMPONENT] [--markdown]      COMPONENT: shared, 2d or dem (default: all)
//
// scripts/gen_case_docs.sh writes `segmix keys --markdown` into docs/cases.md; the CTest
// Docs.CaseKeysUpToDate fails when the file differs from it.
#include <fmt/format.h>

#include <array>
#include <iostream>

#include "segmix/cli/common.hpp"
#include "segmix/config/key_table.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/numerics2d/case_2d.hpp"

namespace segmix::cli {

namespace {

struct KeysOptions {
  std::string component;
  bool markdown = false;
};

std::array<const config::KeyTable*, 3> all_tables() {
  return {&config::shared_keys(), &numerics2d::keys_2d(), &dem::dem_keys()};
}

int print_keys(const KeysOptions& o) {
  bool found = false;
  for (const auto* t : all_tables()) {
    if (!o.component.empty() && t->component != o.component) continue;
    if (found) std::cout << '\n';
    std::cout << (o.markdown ? config::markdown(*t) : config::plain_text(*t));
    found = true;
  }
  if (!found) throw config::InputError("COMPONENT", o.component, "expected shared, 2d or dem");
  return 0;
}

}  // namespace

void register_keys(CLI::App& app, int& exit_status) {
  auto o = std::make_shared<KeysOptions>();
  auto* sub = app.add_subcommand(
      "keys", "List the case keys (type, unit, default, constraint, meaning) of each component");
  sub->add_option("COMPONENT", o->component, "shared, 2d or dem (default: all)");
  sub->add_flag("--markdown", o->markdown, "Print the tables as docs/cases.md has them");
  sub->callback([o, &exit_status] { exit_status = guarded([o] { return print_keys(*o); }); });
}

}  // namespace segmix::cli
