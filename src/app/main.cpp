// segmix: segregation and mixing of bidisperse granular mixtures in confined shear flows.
//
// One executable, one subcommand per job; each subcommand lives in src/cli/cmd_<name>.cpp and
// registers its own options, so --help is generated from the same table the parser uses.

#include <CLI/CLI.hpp>

#include "segmix/cli/common.hpp"
#include "segmix/io/schema.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "segmix: predicts whether a bidisperse granular bed segregates or mixes under shear and "
      "confining pressure (continuum segregation-diffusion model and DEM)",
      "segmix"};
  app.require_subcommand(1);
  // The version, its git commit, the output schema and the libraries it was built with.
  app.set_version_flag("--version", segmix::io::provenance_line());
  int exit_status = 0;
  segmix::cli::register_steady(app, exit_status);
  segmix::cli::register_run(app, exit_status);
  segmix::cli::register_sweep(app, exit_status);
  segmix::cli::register_dem(app, exit_status);
  segmix::cli::register_compare(app, exit_status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and --version exit 0; every malformed command line is bad input: status 2.
    return app.exit(e) == 0 ? 0 : segmix::config::kExitBadInput;
  }
  return exit_status;
}
