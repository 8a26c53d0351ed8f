#pragma once
// Checkpoints of a DEM shear-cell run (docs/dem.md section 5). Binary, little-endian host format:
//
//   "SGMXDEM\0"  8 bytes magic
//   u32 version (kCheckpointVersion), u32 reserved (0)
//   u64 payload size
//   payload: the case text, its source name and the --set overrides (so a restart rebuilds the
//            same parameters), the engine state (all particle arrays, the neighbour list with
//            its spring history, the walls, the stabiliser, time and step counters), the
//            shear-cell phase and every measurement so far
//   u64 FNV-1a checksum of the payload
//
// Written under a temporary name and renamed (io::AtomicOutput), after an fsync, so a kill at
// any moment leaves either the previous or the new checkpoint, never a torn one. Restoring
// the state and continuing gives bitwise the trajectory of an uninterrupted run.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "segmix/dem/shear_cell.hpp"

namespace segmix::dem {

// 2: two-stage settling state; 3: per-particle force and torque arrays dropped; 4: the
// pending rebuild of the pipelined time loop (bit 1 of the rebuild flags); 5: the velocity
// profile's mass x height accumulator
inline constexpr std::uint32_t kCheckpointVersion = 5;

/// Where a run's parameters came from, stored in its checkpoints.
struct CaseOrigin {
  std::string text;                    // TOML text of the case (file contents or built-in)
  std::string source;                  // name used in messages
  std::vector<std::string> overrides;  // --set overrides, in order
};

/// Write `cell` (with `origin`) atomically to `path`. Throws std::runtime_error on I/O errors.
void write_checkpoint(const std::filesystem::path& path, const ShearCell& cell,
                      const CaseOrigin& origin);

/// Read the case origin of a checkpoint (to rebuild the parameters before restore).
/// Throws config::InputError (source = path) if the file is missing, torn or of another
/// version (the message names the version and what to do).
CaseOrigin read_checkpoint_origin(const std::filesystem::path& path);

/// Restore the state saved in `path` into `cell` (constructed from the same case).
void restore_checkpoint(const std::filesystem::path& path, ShearCell& cell);

/// The cell of (c, d) built directly from the checkpoint `path` (no random fill first), ready
/// to continue. Throws config::InputError like read_checkpoint_origin.
ShearCell restore_shear_cell(const std::filesystem::path& path, const config::Case& c,
                             const DemParams& d);

}  // namespace segmix::dem
