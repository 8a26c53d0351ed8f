#pragma once
// Shared conventions of every segmix subcommand: the positional CASE, repeatable --set, --json
// and -o, and the translation of errors into exit statuses:
//   0 success, 2 bad input (a malformed command line, InputError, an output path that is an input,
//   a device or in use by another run), 3 a run stopped early that kept a valid file of what it
//   computed (a numerical failure, or a disk that filled up midway), 4 an output that could not be
//   written at all (io::WriteError) or an internal error, 128 + N a run stopped by signal N
//   (SIGINT 130, SIGTERM 143) after publishing what it computed. docs/output-safety.md.

#include <CLI/CLI.hpp>
#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "segmix/config/calibration_envelope.hpp"
#include "segmix/config/case.hpp"
#include "segmix/io/output_guard.hpp"
#include "segmix/numerics2d/case_2d.hpp"

namespace segmix::compare {
struct CompareOptions;
}

namespace segmix::cli {

inline constexpr int kExitNumericalFailure = 3;
inline constexpr int kExitInternalError = 4;

/// Raised by drivers when an integrator or nonlinear solver fails; the message says where.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Print a command's --json result on stdout (one line, or indented by `indent`). A number in
/// it that is not finite is a numerical failure naming its key, and nothing is printed: JSON
/// has no NaN, and a null where a figure belongs would pass for "not measured".
void print_json(const nlohmann::json& result, int indent = -1);

struct CommonOptions {
  std::optional<std::filesystem::path> case_path;  // positional CASE.toml; empty = built-in case
  std::vector<std::string> overrides;              // --set SECTION.KEY=VALUE, in order
  bool json = false;                               // --json: one JSON object on stdout
  std::optional<std::filesystem::path> h5_output;  // -o FILE.h5
};

/// Declare CASE, --set, --json and -o on `sub` (help text lives here, once).
void add_common_options(CLI::App& sub, CommonOptions& opts);

/// The case of a continuum command, read once: config::Case for numerics.dimension = 1 (a 2D
/// key is an error naming it), numerics2d::Case2D for 2. The [dem] section is left aside (a
/// DEM case runs in the continuum too).
std::variant<config::Case, numerics2d::Case2D> load_continuum_case(
    const std::optional<std::filesystem::path>& path, std::span<const std::string> overrides);

/// The same, as the shared case (steady and sweep reject dimension 2 themselves).
config::Case load_shared_case(const std::optional<std::filesystem::path>& path,
                              std::span<const std::string> overrides);

/// load_shared_case for `opts` (the command checks its outputs with an io::OutputGuard).
config::Case load_case(const CommonOptions& opts);

/// Declare the inputs of a continuum case on `guard`: the case file (when one was given) and the
/// files the case names (initial.file; velocity.file in 2D), so no output may replace them.
void declare_inputs(io::OutputGuard& guard, const std::optional<std::filesystem::path>& case_path,
                    const config::Case& c);
void declare_inputs(io::OutputGuard& guard, const std::optional<std::filesystem::path>& case_path,
                    const numerics2d::Case2D& c);

/// False on the ranks of an MPI run other than the first (read from the launcher's environment,
/// no MPI call): they neither report errors nor write nor lock outputs.
bool is_first_rank();

/// The command line split in two: PETSc's options (a single dash and a name of two or more
/// characters, e.g. -options_left, -ksp_type gmres, -help, with the value that follows unless it
/// starts with '-'), and everything else for segmix's own parser, which would read
/// -options_left as "-o ptions_left". segmix's short options are one letter (-o FILE, -h).
struct CommandLine {
  std::vector<std::string> segmix;  // argv[0] first
  std::vector<std::string> petsc;   // in order
};
CommandLine split_command_line(int argc, const char* const* argv);

/// The subcommand of a split command line: its first argument that is not an option ("" if
/// none).
std::string subcommand_of(const CommandLine& line);

/// `message` as one bounded line: newlines become "; ", beyond 2000 characters it is cut.
std::string one_line(std::string_view message);

/// A case outside its calibration (config/calibration_envelope.hpp): one line on stderr per range
/// it leaves, "segmix COMMAND: note: FILE: flow.shear_rate = 60 1/s is outside the
/// calibration's DEM runs (5-40 1/s): the closure is extrapolated" (first rank only); nothing
/// inside the ranges or without a [calibration] section. The exit status is not changed.
void note_calibration_envelope(std::string_view command, const config::Case& c);
/// The calibration of a calibrated case as one line of a text summary, without its label: "22
/// DEM runs (gdot 5-40 1/s, P 0.5-20 rho_B g h, h 0.0175-0.05 m), held out within 5.7 % of
/// yR_f on average; this case is within them" ("outside them in flow.shear_rate" otherwise);
/// empty without a [calibration] section. How far a calibrated answer can be trusted, where
/// the user reads the answer.
std::string calibration_summary(const config::Case& c);
/// What the --help of steady, run and sweep says of it (docs/cli.md is generated from it).
inline constexpr const char* kCalibrationEnvelopeHelp =
    "A calibrated case (segmix calibrate -o) records in [calibration] the ranges of shear rate, "
    "overburden (in rho_B g h) and height of the DEM runs it was fitted to: a case outside "
    "them is solved as usual (exit 0) with a note on stderr for each range it leaves, e.g. "
    "\"segmix steady: note: FILE: flow.shear_rate = 60 1/s is outside the calibration's DEM "
    "runs (5-40 1/s): the closure is extrapolated\"; the text summary has a line "
    "\"calibration\" with the runs' ranges, the calibration's held-out yR_f error and whether "
    "the case is within them";

/// Run `body`, mapping exceptions to the exit statuses above with one message on stderr.
int guarded(const std::function<int()>& body);

/// Each subcommand registers itself: declares its options and sets its callback, which stores
/// the exit status in `exit_status`.
/// T0:T1 of the option `option` (seconds of sheared time, 0 <= T0 < T1); InputError naming
/// the option otherwise.
std::pair<double, double> parse_window(const std::string& text, const std::string& option);
/// --diffusion-window: "plateau", or T0:T1.
void set_diffusion_window(compare::CompareOptions& options, const std::string& text);

void register_steady(CLI::App& app, int& exit_status);
/// `petsc_options`: the PETSc part of the command line, for 2D runs (must outlive the parse).
void register_run(CLI::App& app, int& exit_status, const std::vector<std::string>& petsc_options);
void register_sweep(CLI::App& app, int& exit_status);
void register_dem(CLI::App& app, int& exit_status);
void register_compare(CLI::App& app, int& exit_status);
void register_calibrate(CLI::App& app, int& exit_status);
void register_keys(CLI::App& app, int& exit_status);

}  // namespace segmix::cli
