// segmix dem: the companion discrete-element shear cell (docs/dem.md).
//
//   segmix dem [CASE.toml] [--set K=V]... [-o FILE.h5] [--json] [--threads N]
//              [--checkpoint FILE] [--restart FILE] [--quiet] [--dry-run]
//
// The case is parsed once (dem::load_dem_case): the shared sections as for the continuum solver
// and the [dem] section from the same reader; a key of neither is an error.
// Exit statuses as for every subcommand (common.hpp); an interrupted run (SIGINT/SIGTERM) exits
// with 128 + signal after writing its checkpoint. Every output (-o and its XDMF, the checkpoint,
// the snapshot collection) is checked and locked before the box is filled (io/output_guard.hpp);
// a restart may change only the keys of dem/restart.hpp (docs/output-safety.md).
#include <fmt/format.h>

#include <array>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem_case.hpp"
#include "segmix/cli/common.hpp"
#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/dem/restart.hpp"
#include "segmix/dem/run.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/interrupt.hpp"
#include "segmix/io/output_guard.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::cli {

namespace {

struct DemOptions {
  CommonOptions common;
  std::optional<std::filesystem::path> restart;
  std::optional<std::filesystem::path> checkpoint;
  int threads = 0;
  bool quiet = false;
  bool dry_run = false;
};

}  // namespace

dem::CaseOrigin case_origin(const CommonOptions& o) {
  dem::CaseOrigin origin;
  if (o.case_path) {
    std::ifstream in(*o.case_path);
    if (!in) throw config::InputError(o.case_path->string(), "", "cannot open the case file");
    std::ostringstream ss;
    ss << in.rdbuf();
    origin.text = ss.str();
    origin.source = o.case_path->string();
  } else {
    origin.text = std::string(config::default_case_toml());
    origin.source = std::string(config::kDefaultCaseName);
  }
  origin.overrides = o.overrides;
  return origin;
}

DemCase parse_dem_case(const dem::CaseOrigin& origin) {
  auto loaded = dem::load_dem_case(origin.text, origin.source, origin.overrides);
  DemCase out{std::move(loaded.shared), std::move(loaded.dem), {}, std::move(loaded.resolved_dem)};
  out.resolved_case = out.c.resolved_toml;
  return out;
}

namespace {

int run_dem(const DemOptions& o) {
  dem::CaseOrigin origin;
  if (o.restart) {
    if (o.common.case_path)
      throw config::InputError("--restart", "",
                               "give either CASE or --restart, not both (the "
                               "checkpoint carries its case)");
    origin = dem::read_checkpoint_origin(*o.restart);
    origin.overrides.insert(origin.overrides.end(), o.common.overrides.begin(),
                            o.common.overrides.end());
  } else {
    origin = case_origin(o.common);
  }
  DemCase dc = parse_dem_case(origin);
  if (o.restart) {
    // The checkpoint's own case against the one with this run's --set (dem/restart.hpp).
    const DemCase saved = parse_dem_case(dem::read_checkpoint_origin(*o.restart));
    dem::check_restart_case(saved.resolved_case, dc.resolved_case, "--restart");
  }
  const config::Case& c = dc.c;
  dem::DemParams& d = dc.d;
  // --threads overrides dem.threads: the bounds of its table entry.
  if (const auto& b = dem::dem_keys()["dem.threads"].bounds; !b.contains(o.threads)) {
    throw config::InputError(
        "--threads", "",
        fmt::format("= {} must lie in [{}, {}] (as dem.threads; 0 = all cores)", o.threads, b.lo,
                    b.hi));
  }
  if (o.threads > 0) d.threads = o.threads;

  dem::RunOptions ro;
  io::OutputGuard guard;
  if (o.common.case_path) guard.input(*o.common.case_path, "the case file");
  if (o.common.h5_output) ro.output = guard.result_output(*o.common.h5_output, "-o");
  ro.restart = o.restart;
  if (o.checkpoint)
    ro.checkpoint = o.checkpoint;
  else if (!d.checkpoint.empty())
    ro.checkpoint = std::filesystem::path(d.checkpoint);
  else if (o.restart)
    ro.checkpoint = o.restart;
  else if (ro.output)
    ro.checkpoint = std::filesystem::path(ro.output->string() + ".ckpt");
  // A restart may go on writing the checkpoint it continues (read whole before the run); any
  // other output may not replace it.
  if (o.restart && !(ro.checkpoint && io::same_file(*ro.checkpoint, *o.restart)))
    guard.input(*o.restart, "the --restart checkpoint");
  if (ro.checkpoint) guard.output(*ro.checkpoint, "--checkpoint");
  if (d.snapshot_interval > 0.0) {
    if (!d.snapshot_prefix.empty())
      ro.snapshot_prefix = d.snapshot_prefix;
    else if (ro.output)
      ro.snapshot_prefix = (ro.output->parent_path() / ro.output->stem()).string() + "_snap";
    else
      ro.snapshot_prefix = "segmix_dem_snap";
    // The collection is locked; the numbered files are checked by their first names.
    guard.output(ro.snapshot_prefix + ".pvd", "dem.snapshot_prefix");
    guard.output(dem::snapshot_name(ro.snapshot_prefix, "", 0), "dem.snapshot_prefix", "", false);
    guard.output(dem::snapshot_name(ro.snapshot_prefix, "-walls", 0), "dem.snapshot_prefix", "",
                 false);
  }
  // A dry run writes nothing: its outputs are checked, not locked.
  guard.check_and_lock(!o.dry_run);

  if (o.dry_run) {
    // Validate and fill the box only: the particle count and the run's size, no time step.
    double fill_height = 0.0;
    const dem::Particles p = dem::fill_box(c, d, fill_height);
    const dem::EngineParams ep = dem::engine_params(c, d);
    nlohmann::json j;
    j["command"] = "dem";
    j["dry_run"] = true;
    j["particles"] = p.size();
    std::size_t rising = 0;
    for (auto s : p.species) rising += s == 1 ? 1 : 0;
    j["rising_particles"] = rising;
    j["dt"] = ep.dt;
    j["shear_steps"] = std::llround(c.run.t_end / ep.dt);
    j["fill_height"] = fill_height;
    j["length"] = ep.length;
    j["width"] = ep.width;
    j["top_wall_mass"] = c.overburden() * ep.length * ep.width / c.flow.gravity;
    j["overburden"] = c.overburden();
    print_json(j, 2);
    return 0;
  }

  // Installed before the fill, so a signal during it stops the run at its first block.
  const io::StopSignals stop;
  ro.progress = !o.quiet;
  ro.resolved_case = dc.resolved_case;
  ro.resolved_dem = dc.resolved_dem;

  dem::RunOutcome out;
  try {
    out = dem::run_shear_cell(c, d, origin, ro);
  } catch (const dem::InstabilityError& e) {
    throw NumericalFailure(e.what());  // says which checkpoint, if any, the run can resume from
  } catch (const dem::ThreadStartError& e) {
    // Nothing has been computed yet: the machine's limits make the request bad input.
    throw config::InputError(o.threads ? "--threads" : c.source, o.threads ? "" : "dem.threads",
                             fmt::format("{}; lower it", e.what()));
  }
  const dem::Summary& s = out.summary;
  if (o.common.json) {
    nlohmann::json j;
    j["command"] = "dem";
    j["status"] = out.info.status;
    io::add_scalars(j, dem::summary_numbers(s, out.info));  // the results file's names
    j["shear_wall_s"] = out.info.shear_wall_s;
    j["overburden"] = c.overburden();
    j["checkpoint"] = ro.checkpoint ? ro.checkpoint->string() : std::string();
    j["software"] = io::provenance_json();
    j["velocity_profile"] = {
        {"y", s.profile_y}, {"y_particles", s.profile_y_particles}, {"u_x_mean", s.profile_ux}};
    if (s.D_y_band_windows > 0)
      j["D_y_profile"] = {{"y", s.D_y_band_y},
                          {"D_y", s.D_y_band},
                          {"D_y_error", s.D_y_band_error},
                          {"windows", s.D_y_band_windows}};
    print_json(j, 2);
  }
  return out.signal ? 128 + out.signal : 0;
}

}  // namespace

void register_dem(CLI::App& app, int& exit_status) {
  auto o = std::make_shared<DemOptions>();
  auto* sub = app.add_subcommand(
      "dem", "Discrete-element shear cell: settle, shear, measure c(y), yR, u_x, P, phi, D_z");
  add_common_options(*sub, o->common);
  sub->add_option("--restart", o->restart,
                  "Continue the run saved in this checkpoint (its case and --set overrides are "
                  "reused; further --set apply on top, e.g. a longer run.t_end)")
      ->type_name("FILE");
  sub->add_option("--checkpoint", o->checkpoint,
                  "Write periodic checkpoints here (default: dem.checkpoint, else the --restart "
                  "file, else FILE.h5.ckpt beside -o)")
      ->type_name("FILE");
  sub->add_option("--threads", o->threads,
                  "Threads of the time step (default: dem.threads; 0 = all cores)");
  sub->add_flag("--quiet", o->quiet, "No progress lines on stderr");
  sub->add_flag("--dry-run", o->dry_run,
                "Validate the case and fill the box, print the particle count and run size as "
                "JSON, and stop");
  register_dem_export(*sub, exit_status);
  // `segmix dem export ...` runs only its own callback
  sub->callback([o, sub, &exit_status] {
    if (sub->get_subcommands().empty()) exit_status = guarded([o] { return run_dem(*o); });
  });
}

}  // namespace segmix::cli
