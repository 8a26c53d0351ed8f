// segmix dem export: write the shear cell of a case as an input deck for another DEM engine
// (docs/scale.md). Only LAMMPS for now:
//
//   segmix dem export --engine lammps [CASE.toml] DIR [--set K=V]... [--max-tc-error X] [--json]
//
// The deck holds segmix's own fill of the case (same seed), so a LAMMPS run starts from the
// particles `segmix dem CASE` would use. Exit 2 for bad input (as every subcommand), including a
// DIR that already holds a deck or its outputs.
#include <fmt/format.h>

#include <toml++/toml.h>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem_case.hpp"
#include "segmix/dem/export_lammps.hpp"

namespace segmix::cli {

namespace {

struct ExportOptions {
  std::string engine;
  std::filesystem::path case_or_dir;            // first positional
  std::optional<std::filesystem::path> second;  // DIR when a CASE is given
  std::vector<std::string> overrides;
  double max_tc_error = dem::LammpsExportOptions{}.max_collision_time_error;
  bool json = false;
};

/// One TOML case: the shared sections as resolved, with the [dem] table as resolved (the first
/// pass holds only the [dem] keys the user wrote) and dem.type_map set to the deck's types, so
/// that `segmix compare` reads the run's dumps with the directory's own case.
std::string merged_case(const DemCase& dc, const std::string& type_map) {
  toml::table all = toml::parse(dc.resolved_case);
  toml::table dem = toml::parse(dc.resolved_dem);
  if (auto* t = dem["dem"].as_table()) {
    t->insert_or_assign("type_map", type_map);
    all.insert_or_assign("dem", *t);
  }
  std::ostringstream out;
  out << all << '\n';
  return out.str();
}

int run_export(const ExportOptions& o) {
  if (o.engine != "lammps")
    throw config::InputError("--engine", "",
                             fmt::format("unknown engine \"{}\" (known: lammps)", o.engine));
  if (!(o.max_tc_error > 0.0 && o.max_tc_error < 0.5))
    throw config::InputError("--max-tc-error", "", "must be in (0, 0.5)");
  CommonOptions common;
  common.overrides = o.overrides;
  std::filesystem::path dir = o.case_or_dir;
  if (o.second) {
    common.case_path = o.case_or_dir;
    dir = *o.second;
  }
  const dem::CaseOrigin origin = case_origin(common);
  const DemCase dc = parse_dem_case(origin);
  dem::LammpsExportOptions eo;
  eo.max_collision_time_error = o.max_tc_error;
  dem::LammpsDeck deck = dem::build_lammps_deck(dc.c, dc.d, origin.source, eo);
  deck.resolved_case = merged_case(dc, deck.type_map);
  dem::write_lammps_deck(deck, dir);
  if (o.json) {
    nlohmann::json j;
    j["command"] = "dem export";
    j["engine"] = o.engine;
    j["directory"] = dir.string();
    j["particles"] = deck.particles;
    j["atom_types"] = deck.types.bins.size();
    j["collision_time_error"] = deck.types.collision_time_error;
    j["restitution_error"] = deck.types.restitution_error;
    j["wall_collision_time_error"] = deck.types.wall_collision_time_error;
    j["wall_restitution_error"] = deck.types.wall_restitution_error;
    print_json(j, 2);
  } else {
    std::cout << fmt::format(
        "wrote {} ({} particles, {} atom types; t_c within {:.3g} %, e within {:.3g} %); run: "
        "cd {} && mpirun -n N lmp -in {}\n",
        dir.string(), deck.particles, deck.types.bins.size(),
        100.0 * deck.types.collision_time_error, 100.0 * deck.types.restitution_error, dir.string(),
        dem::kLammpsInputName);
  }
  return 0;
}

}  // namespace

void register_dem_export(CLI::App& dem, int& exit_status) {
  auto o = std::make_shared<ExportOptions>();
  auto* sub = dem.add_subcommand(
      "export", "Write the case's shear cell as an input deck for another DEM engine (LAMMPS)");
  sub->add_option("--engine", o->engine, "Target engine (lammps)")->required();
  sub->add_option("CASE_OR_DIR", o->case_or_dir,
                  "Case file (TOML); without a second positional, the output directory for the "
                  "built-in default case")
      ->required();
  sub->add_option("DIR", o->second, "Output directory (created; must not hold a deck)");
  sub->add_option("--set", o->overrides,
                  "Override a case key, SECTION.KEY=VALUE (repeatable, applied in order)")
      ->type_name("SECTION.KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_option("--max-tc-error", o->max_tc_error,
                  "Bound on the relative collision-time error that picks the number of atom "
                  "types per species (default 0.01)");
  sub->add_flag("--json", o->json, "Print one JSON object describing the deck on stdout");
  sub->callback([o, &exit_status] { exit_status = guarded([o] { return run_export(*o); }); });
}

}  // namespace segmix::cli
