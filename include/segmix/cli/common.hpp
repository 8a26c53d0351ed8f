#pragma once
// Shared conventions of every segmix subcommand: the positional CASE, repeatable --set, --json
// and -o, and the translation of errors into exit statuses:
//   0 success, 2 bad input (a malformed command line or InputError), 3 a numerical failure (the
//   output computed so far is kept), 4 an internal or I/O error.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"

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

/// Load the case named by `opts` (or the built-in default case) and check -o is writable.
config::Case load_case(const CommonOptions& opts);

/// Run `body`, mapping exceptions to the exit statuses above with one message on stderr.
int guarded(const std::function<int()>& body);

/// Each subcommand registers itself: declares its options and sets its callback, which stores
/// the exit status in `exit_status`.
void register_steady(CLI::App& app, int& exit_status);
void register_run(CLI::App& app, int& exit_status);
void register_sweep(CLI::App& app, int& exit_status);
void register_dem(CLI::App& app, int& exit_status);
void register_compare(CLI::App& app, int& exit_status);

}  // namespace segmix::cli
