#include "segmix/cli/common.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <new>
#include <string_view>
#include <utility>

#include "segmix/compare/comparison.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/json_summary.hpp"

namespace segmix::cli {

void add_common_options(CLI::App& sub, CommonOptions& opts) {
  sub.add_option("CASE", opts.case_path,
                 "Case file (TOML, SI units); without it the built-in default case is used");
  sub.add_option(
         "--set", opts.overrides,
         "Override a case key, SECTION.KEY=VALUE (repeatable, applied in order; `segmix keys` "
         "lists every key)")
      ->type_name("SECTION.KEY=VALUE")
      ->allow_extra_args(false);
  sub.add_flag("--json", opts.json, "Print one JSON object with the results on stdout");
  sub.add_option("-o,--output", opts.h5_output,
                 "Write the results to this HDF5 file (F.xmf names the XDMF of "
                 "run, steady and dem; its HDF5 is then F.h5; docs/output-safety.md)")
      ->type_name("FILE.h5");
}

std::variant<config::Case, numerics2d::Case2D> load_continuum_case(
    const std::optional<std::filesystem::path>& path, std::span<const std::string> overrides) {
  auto reader = config::open_case(path, overrides);
  auto shared = config::read_case(reader);
  reader.ignore_section("dem");
  if (shared.numerics.dimension == 2) {
    auto c = numerics2d::read_case_2d(reader, std::move(shared));
    config::finish_case(reader, c);
    return c;
  }
  numerics2d::reject_2d_keys(reader, shared);
  config::finish_case(reader, shared);
  return shared;
}

config::Case load_shared_case(const std::optional<std::filesystem::path>& path,
                              std::span<const std::string> overrides) {
  return std::visit([](auto&& c) -> config::Case { return std::forward<decltype(c)>(c); },
                    load_continuum_case(path, overrides));
}

config::Case load_case(const CommonOptions& opts) {
  return load_shared_case(opts.case_path, opts.overrides);
}

void declare_inputs(io::OutputGuard& guard, const std::optional<std::filesystem::path>& case_path,
                    const config::Case& c) {
  if (case_path) guard.input(*case_path, "the case file");
  if (!c.initial.file.empty()) guard.input(c.initial.file, "the initial profile (initial.file)");
}

void declare_inputs(io::OutputGuard& guard, const std::optional<std::filesystem::path>& case_path,
                    const numerics2d::Case2D& c) {
  declare_inputs(guard, case_path, static_cast<const config::Case&>(c));
  if (!c.velocity.file.empty()) guard.input(c.velocity.file, "the velocity file (velocity.file)");
}

namespace {
bool is_petsc_option(std::string_view a) {
  return a.size() >= 3 && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[1]));
}
}  // namespace

CommandLine split_command_line(int argc, const char* const* argv) {
  CommandLine line;
  for (int k = 0; k < argc; ++k) {
    const std::string_view a = argv[k];
    if (k == 0 || !is_petsc_option(a)) {
      line.segmix.emplace_back(a);
      continue;
    }
    line.petsc.emplace_back(a);
    if (k + 1 < argc && argv[k + 1][0] != '-') line.petsc.emplace_back(argv[++k]);
  }
  return line;
}

std::string subcommand_of(const CommandLine& line) {
  for (std::size_t k = 1; k < line.segmix.size(); ++k)
    if (!line.segmix[k].starts_with('-')) return line.segmix[k];
  return "";
}

// Under mpirun every rank runs the same command; only the first one reports, so a bad input
// gives one message, not one per rank. (Read from the launcher's environment: no MPI call.)
bool is_first_rank() {
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    if (const char* v = std::getenv(var)) return std::string_view(v) == "0";
  }
  return true;
}

namespace {
std::ostream& report() {
  static std::ostream null_stream(nullptr);
  return is_first_rank() ? std::cerr : null_stream;
}
}  // namespace

void note_calibration_envelope(std::string_view command, const config::Case& c) {
  const auto envelope = config::calibration_envelope(c);
  if (!envelope) return;
  for (const auto& e : envelope->outside)
    report() << "segmix " << command << ": note: " << one_line(config::describe(c, e)) << '\n';
}

std::string calibration_summary(const config::Case& c) {
  const auto envelope = config::calibration_envelope(c);
  if (!envelope || !c.calibration) return "";
  const auto& k = *c.calibration;
  std::vector<std::string> ranges;
  const auto range = [&](const char* name, const std::optional<config::CalibrationRange>& r,
                         const char* unit) {
    if (r) ranges.push_back(fmt::format("{} {:g}-{:g} {}", name, r->min, r->max, unit));
  };
  range("gdot", k.shear_rate, "1/s");
  range("P", k.overburden_lithostatic, "rho_B g h");
  range("h", k.height, "m");
  std::string out = k.runs ? fmt::format("{} DEM run{}", *k.runs, *k.runs == 1 ? "" : "s")
                           : std::string("DEM runs");
  if (!ranges.empty()) out += fmt::format(" ({})", fmt::join(ranges, ", "));
  if (k.held_out_yR_f_error)
    out += fmt::format(", held out within {:.2g} % of yR_f on average",
                       100.0 * *k.held_out_yR_f_error);
  if (envelope->within()) return out + "; this case is within them";
  std::vector<std::string_view> left;
  for (const auto& e : envelope->outside) left.push_back(e.quantity);
  return out +
         fmt::format("; this case is outside them in {} (extrapolated)", fmt::join(left, ", "));
}

std::string one_line(std::string_view message) {
  // A message is one line of stderr (a library's text may hold newlines), and bounded: the
  // user's values in it are already cut (config::echo), this is the last guard.
  constexpr std::size_t kMaxMessage = 2000;
  std::string out;
  for (const char ch : message.substr(0, kMaxMessage)) {
    if (ch == '\n' || ch == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out += ch;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  if (message.size() > kMaxMessage) out += fmt::format("... ({} characters)", message.size());
  return out;
}

void print_json(const nlohmann::json& result, int indent) {
  if (const auto at = io::first_non_finite(result))
    throw NumericalFailure(fmt::format(
        "the result's {} is not a finite number; nothing printed (a bug: please report it)", *at));
  std::cout << result.dump(indent) << '\n';
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const config::InputError& e) {
    report() << "segmix: error: " << one_line(e.what()) << '\n';
    return config::kExitBadInput;
  } catch (const NumericalFailure& e) {
    report() << "segmix: numerical failure: " << one_line(e.what()) << '\n';
    return kExitNumericalFailure;
  } catch (const io::PartialOutputError& e) {
    report() << "segmix: error: " << one_line(e.what()) << '\n';
    return kExitNumericalFailure;  // stopped early with a valid partial file, as a failed run
  } catch (const io::WriteError& e) {
    report() << "segmix: error: " << one_line(e.what()) << '\n';
    return kExitInternalError;
  } catch (const std::bad_alloc&) {
    // The commands refuse runs beyond the machine's memory before they start
    // (config/resources.hpp); reaching here means an estimate missed an allocation.
    report() << "segmix: internal error: out of memory (std::bad_alloc)\n";
    return kExitInternalError;
  } catch (const std::exception& e) {
    report() << "segmix: internal error: " << one_line(e.what()) << '\n';
    return kExitInternalError;
  }
}

// T0:T1 of the option `option` (seconds of sheared time).
std::pair<double, double> parse_window(const std::string& text, const std::string& option) {
  const auto colon = text.find(':');
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(v))
      throw config::InputError(option, text, fmt::format("\"{}\" is not a number", s));
    return v;
  };
  if (colon == std::string::npos)
    throw config::InputError(option, text, "must be T0:T1 (seconds of sheared time)");
  const double t0 = number(text.substr(0, colon)), t1 = number(text.substr(colon + 1));
  if (!(t1 > t0 && t0 >= 0.0)) throw config::InputError(option, text, "needs 0 <= T0 < T1");
  return {t0, t1};
}

void set_diffusion_window(compare::CompareOptions& options, const std::string& text) {
  if (text == "plateau")
    options.diffusion_on_plateau = true;
  else
    options.diffusion_window = parse_window(text, "--diffusion-window");
}

}  // namespace segmix::cli
