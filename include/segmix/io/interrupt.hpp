#pragma once
// StopSignals: SIGINT and SIGTERM ask a long run to stop at its next safe point instead of
// killing it (docs/output-safety.md). While a StopSignals object lives, the two signals only set
// a flag; the run looks at requested() where its state is consistent (after an output time, a
// sweep value, a block of DEM steps), publishes what it computed as a valid file, removes its
// temporaries and exits with 128 + the signal (130 for SIGINT, 143 for SIGTERM), the shell's
// convention for a process ended by a signal. The previous handlers come back at destruction.

#include <csignal>
#include <string>

namespace segmix::io {

class StopSignals {
 public:
  /// Install the handlers (after PETSc's, which would otherwise abort the run: PETSc installs
  /// its own at initialisation). The outermost of nested StopSignals clears a signal left from
  /// an earlier run; an inner one (installed again after PETSc) keeps what the outer one saw.
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal received (SIGINT or SIGTERM) since construction, 0 if none.
  static int requested() noexcept;
  /// The exit status of a run stopped by `signal`: 128 + signal.
  static int exit_status(int signal) noexcept { return 128 + signal; }
  /// The status attribute of a file the signal cut short: "interrupted by signal N" ("... by a
  /// signal" on an MPI rank that did not receive it itself).
  static std::string status();

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace segmix::io
