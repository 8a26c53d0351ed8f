#pragma once
// Shared conventions of every segmix subcommand: the positional CASE, repeatable --set, --json
// and -o, and the translation of errors into exit statuses:
//   0 success, 2 bad input (a malformed command line or InputError), 3 a numerical failure (the
//   output computed so far is kept), 4 an internal or I/O error.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/numerics2d/case_2d.hpp"

namespace segmix::cli {

inline constexpr int kExitNumericalFailure = 3;
inline constexpr int kExitInternalError = 4;

/// Raised by drivers when an integrator or nonlinear solver fails; the message says where.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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

/// load_shared_case for `opts`, and check -o is writable.
config::Case load_case(const CommonOptions& opts);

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

/// Run `body`, mapping exceptions to the exit statuses above with one message on stderr.
int guarded(const std::function<int()>& body);

/// Each subcommand registers itself: declares its options and sets its callback, which stores
/// the exit status in `exit_status`.
void register_steady(CLI::App& app, int& exit_status);
/// `petsc_options`: the PETSc part of the command line, for 2D runs (must outlive the parse).
void register_run(CLI::App& app, int& exit_status, const std::vector<std::string>& petsc_options);
void register_sweep(CLI::App& app, int& exit_status);
void register_dem(CLI::App& app, int& exit_status);
void register_compare(CLI::App& app, int& exit_status);
void register_calibrate(CLI::App& app, int& exit_status);
void register_keys(CLI::App& app, int& exit_status);

}  // namespace segmix::cli
