#include "segmix/cli/common.hpp"

#include <fmt/format.h>

#include <iostream>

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

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const config::InputError& e) {
    std::cerr << "segmix: error: " << e.what() << '\n';
    return config::kExitBadInput;
  } catch (const NumericalFailure& e) {
    std::cerr << "segmix: numerical failure: " << e.what() << '\n';
    return kExitNumericalFailure;
  } catch (const std::exception& e) {
    std::cerr << "segmix: internal error: " << e.what() << '\n';
    return kExitInternalError;
  }
}

}  // namespace segmix::cli
