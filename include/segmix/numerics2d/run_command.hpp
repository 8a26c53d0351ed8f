#pragma once
// `segmix run CASE.toml` for numerics.dimension = 2: the 2D transient of continuum_2d.hpp on
// MPI_COMM_WORLD, with PETSc options from the command line, HDF5 + XDMF output gathered on
// rank 0 and the text or --json summary printed by rank 0 only.
//
//   dc/dt + div(u c) + d/dy[S(y) gdot c (1 - c)] = div(D grad c), zero flux at y = 0, h,
//   x periodic or walled, u from [velocity], c(x, y, 0) from [initial].
//
// Run in parallel with `mpirun -n N segmix run CASE.toml [-ksp_type ... -pc_type ... -log_view]`.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "segmix/numerics2d/case_2d.hpp"

namespace segmix::numerics2d {

struct Run2DCommand {
  bool json = false;                               // --json: one JSON object on stdout
  std::optional<std::filesystem::path> h5_output;  // the HDF5 file (FILE.xmf is written beside it)
  std::vector<std::string> petsc_options;          // e.g. {"-pc_type", "jacobi", "-log_view"}
};

struct Run2DResult {
  std::optional<std::string> failure;  // the CVODE failure (the output so far is kept), if any
  int signal = 0;                      // SIGINT/SIGTERM that stopped the run at an output time
  double t_last = 0.0;                 // s, the last output time computed
  std::size_t rows = 0;                // output times computed (t = 0 included)
};

/// Run the case. SIGINT/SIGTERM (io/interrupt.hpp) stop every rank at the next output time with
/// the rows so far published. Throws config::InputError for bad input (e.g. a velocity file of
/// the wrong shape), io::WriteError when the first rank cannot write the file (after all ranks
/// stopped together; io::PartialOutputError when rows were published before).
Run2DResult run_2d_command(const Case2D& c, const Run2DCommand& cmd);

}  // namespace segmix::numerics2d
