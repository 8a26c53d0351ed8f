// segmix: segregation and mixing of bidisperse granular mixtures in confined shear flows.
//
// One executable, one subcommand per job; each subcommand lives in src/cli/cmd_<name>.cpp and
// registers its own options, so --help is generated from the same table the parser uses.

#include <CLI/CLI.hpp>

#include <iostream>

#include "segmix/cli/common.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/schema.hpp"

// An exception escaping here comes from building the option tables (a programming error, not
// input: the subcommands map every failure to an exit status in cli::guarded); terminating with
// its message is the right end.
// NOLINTNEXTLINE(bugprone-exception-escape)
int main(int argc, char** argv) {
  segmix::io::prepare_hdf5();  // before any other HDF5 call (hdf5_writer.hpp says why)
  CLI::App app{
      "segmix: predicts whether a bidisperse granular bed segregates or mixes under shear and "
      "confining pressure (continuum segregation-diffusion model and DEM)",
      "segmix"};
  app.require_subcommand(1);
  // The version, its git commit, the output schema and the libraries it was built with.
  app.set_version_flag("--version", segmix::io::provenance_line());
  int exit_status = 0;
  // PETSc's options (-options_left, -log_view, -ksp_type gmres, ...) bypass CLI11, which would
  // read -options_left as "-o ptions_left"; only `segmix run` (2D) hands them to PETSc.
  const auto line = segmix::cli::split_command_line(argc, argv);
  if (!line.petsc.empty() && segmix::cli::subcommand_of(line) != "run") {
    std::cerr << "segmix: error: command line: " << line.petsc.front()
              << ": unknown option (PETSc options are only accepted by segmix run with "
                 "numerics.dimension = 2)\n";
    return segmix::config::kExitBadInput;
  }
  segmix::cli::register_steady(app, exit_status);
  segmix::cli::register_run(app, exit_status, line.petsc);
  segmix::cli::register_sweep(app, exit_status);
  segmix::cli::register_dem(app, exit_status);
  segmix::cli::register_compare(app, exit_status);
  segmix::cli::register_calibrate(app, exit_status);
  segmix::cli::register_keys(app, exit_status);
  std::vector<const char*> args;
  for (const auto& a : line.segmix) args.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(args.size()), args.data());
  } catch (const CLI::ParseError& e) {
    // Help and --version exit 0; every malformed command line is bad input: status 2, with
    // one line on stderr as for every other bad input.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "segmix: error: command line: " << segmix::cli::one_line(e.what())
              << " (segmix --help lists the options)\n";
    return segmix::config::kExitBadInput;
  }
  return exit_status;
}
