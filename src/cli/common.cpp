#include "segmix/cli/common.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <string_view>

#include "segmix/io/atomic_output.hpp"

namespace segmix::cli {

void add_common_options(CLI::App& sub, CommonOptions& opts) {
  sub.add_option("CASE", opts.case_path,
                 "Case file (TOML, SI units); without it the built-in default case is used");
  sub.add_option("--set", opts.overrides,
                 "Override a case key, SECTION.KEY=VALUE (repeatable, applied in order)")
      ->type_name("SECTION.KEY=VALUE")
      ->allow_extra_args(false);
  sub.add_flag("--json", opts.json, "Print one JSON object with the results on stdout");
  sub.add_option("-o,--output", opts.h5_output, "Write the results to this HDF5 file")
      ->type_name("FILE.h5");
}

config::Case load_case(const CommonOptions& opts) {
  auto c = config::load_case(opts.case_path, opts.overrides);
  if (opts.h5_output) io::check_output_path(*opts.h5_output, "-o");
  return c;
}

namespace {
// Under mpirun every rank runs the same command; only the first one reports, so a bad input
// gives one message, not one per rank. (Read from the launcher's environment: no MPI call.)
bool is_first_rank() {
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    if (const char* v = std::getenv(var)) return std::string_view(v) == "0";
  }
  return true;
}
std::ostream& report() {
  static std::ostream null_stream(nullptr);
  return is_first_rank() ? std::cerr : null_stream;
}
}  // namespace

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const config::InputError& e) {
    report() << "segmix: error: " << e.what() << '\n';
    return config::kExitBadInput;
  } catch (const NumericalFailure& e) {
    report() << "segmix: numerical failure: " << e.what() << '\n';
    return kExitNumericalFailure;
  } catch (const std::exception& e) {
    report() << "segmix: internal error: " << e.what() << '\n';
    return kExitInternalError;
  }
}

}  // namespace segmix::cli
