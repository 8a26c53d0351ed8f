#pragma once
// Checkpoints of a DEM shear-cell run (docs/dem.md section 5): an HDF5 file of named fields,
// one group per owner of the state, each written and read by that owner:
//
//   /run           this file: format, version (kCheckpointVersion), the segmix that wrote it,
//                  and the case origin (case text, its source name, the --set overrides), so a
//                  restart rebuilds the same parameters
//   /shear_cell    ShearCell: phase, shear start, the bed at shear start, settling stage
//   /engine        Engine: time, step and rebuild counters, pending rebuilds
//   /particles     Particles: every per-particle array, in the engine's order
//   /neighbours    Neighbours: the half list as it is, with its tangential springs
//   /top_wall      TopWall;  /stabiliser  Stabiliser
//   /measurements  Measurements: series, profiles and accumulators so far
//
// Every dataset carries its units; every byte is under a checksum (io/hdf5_group.hpp). Written
// under a temporary name, fsynced and renamed (io::AtomicOutput), so a kill at any moment
// leaves either the previous or the new checkpoint, never a torn one. Restoring it and
// continuing gives bitwise the trajectory of an uninterrupted run, whatever the thread counts.
// The DEM draws random numbers only for the fill, which a restart does not repeat: there is no
// generator state to save.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "segmix/dem/shear_cell.hpp"

namespace segmix::dem {

// 1-5: the binary format of earlier segmix (magic "SGMXDEM\0", then a u32 version), refused
// with a message saying what to do; 6: HDF5 groups of named fields; 7: with the MSD_y windows
// (/particles/y_origin, /measurements/msd_y_*); 8: and their bands (/measurements/msd_y_band_*)
inline constexpr std::uint32_t kCheckpointVersion = 8;
// The oldest version read: 6 and 7 differ from 8 only in the MSD_y windows and their bands,
// which a restart from them starts afresh (Particles and Measurements read_checkpoint); the
// trajectory continues as it was.
inline constexpr std::uint32_t kOldestReadableVersion = 6;

/// Where a run's parameters came from, stored in its checkpoints.
struct CaseOrigin {
  std::string text;                    // TOML text of the case (file contents or built-in)
  std::string source;                  // name used in messages
  std::vector<std::string> overrides;  // --set overrides, in order
};

/// Write `cell` (with `origin`) atomically to `path`. Throws io::WriteError on I/O errors.
void write_checkpoint(const std::filesystem::path& path, const ShearCell& cell,
                      const CaseOrigin& origin);

/// Read the case origin of a checkpoint (to rebuild the parameters before restore).
/// Throws config::InputError (source = path) if the file is missing, a directory, damaged,
/// truncated or of another version (the message names the versions and what to do).
CaseOrigin read_checkpoint_origin(const std::filesystem::path& path);

/// Restore the state saved in `path` into `cell` (constructed from the same case). Throws
/// like read_checkpoint_origin, leaving `cell` as it was.
void restore_checkpoint(const std::filesystem::path& path, ShearCell& cell);

/// The cell of (c, d) built directly from the checkpoint `path` (no random fill first), ready
/// to continue. Throws config::InputError like read_checkpoint_origin.
ShearCell restore_shear_cell(const std::filesystem::path& path, const config::Case& c,
                             const DemParams& d);

}  // namespace segmix::dem
