#pragma once
// OutputGuard: the checks every command makes on its output paths before any work, and the locks
// that keep a second run off them while it goes (docs/output-safety.md).
//
// A command declares what it reads (the case file, a profile or velocity file, a checkpoint to
// continue, DEM runs to compare) and what it writes (-o and the XDMF beside it, --csv, --plot,
// the checkpoint, the snapshot collection), then calls check_and_lock(). Each output must
//   * lie in an existing, writable directory (check_output_path);
//   * be absent or a regular file: a device, FIFO, socket or directory is refused, since the
//     result is renamed over it (as root, -o /dev/null would replace the system's /dev/null);
//   * not be any input, compared by device and inode when both exist (hard links, symlinks) and
//     by the canonical path otherwise (one not yet created);
//   * not be another output of the same command.
// Then each output is locked: an flock(2) on "<output>.lock" beside it, held until the guard is
// destroyed, so a second run on the same output stops at once with exit status 2 and
// "output F is in use by process PID" instead of taking turns writing it. The lock file holds
// the owner's process id and is removed when the guard is destroyed; one left by a killed run is
// harmless (the kernel dropped its lock) and is taken over by the next run.
// A failure throws config::InputError naming the option, the path and the reason.

#include <filesystem>
#include <string>
#include <vector>

namespace segmix::io {

/// The two files of a result with an XDMF description: the HDF5 file and the XDMF beside it.
struct ResultFiles {
  std::filesystem::path h5;   // the data
  std::filesystem::path xmf;  // its XDMF, same folder and stem, extension .xmf
};
/// -o as given: "F.xmf" names the XDMF (the HDF5 is its sibling F.h5); any other name is the
/// HDF5 file and F.xmf is written beside it. So the XDMF never replaces the data it points at.
ResultFiles result_files(const std::filesystem::path& given);

/// Whether two paths name one file: the same device and inode when both exist, else the same
/// canonical path (symlinks of the existing part resolved).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

class OutputGuard {
 public:
  OutputGuard() = default;
  OutputGuard(const OutputGuard&) = delete;
  OutputGuard& operator=(const OutputGuard&) = delete;
  OutputGuard(OutputGuard&&) noexcept;
  OutputGuard& operator=(OutputGuard&&) noexcept;
  /// Releases the locks and removes their lock files.
  ~OutputGuard();

  /// A file the command reads; `what` names it in messages ("the case file").
  void input(const std::filesystem::path& path, std::string what);
  /// A file the command writes, named by `option` ("-o", "--csv", "dem.snapshot_prefix").
  /// `role` describes a file derived from the option ("the XDMF beside -o F.h5"); empty for the
  /// file the option names. `lock`: false for files too many to lock one by one (snapshots).
  void output(const std::filesystem::path& path, std::string option, std::string role = {},
              bool lock = true);
  /// -o of a command that writes F.h5 and F.xmf (result_files): declares both; returns the
  /// HDF5 path the command writes.
  std::filesystem::path result_output(const std::filesystem::path& given, std::string option);
  /// -o of a command that writes an HDF5 file without an XDMF (sweep, compare): refuses a name
  /// ending in .xmf (which would hold HDF5 data), then output(given, option).
  void data_output(const std::filesystem::path& given, std::string option);

  /// Check every output as the header says, then (when `lock`) lock them in the order declared.
  /// Throws config::InputError; on a failure no lock is held. `lock` = false for the ranks of an
  /// MPI run other than the first (only it writes) and for runs that write nothing.
  void check_and_lock(bool lock = true);

 private:
  struct Input {
    std::filesystem::path path;
    std::string what;
  };
  struct Output {
    std::filesystem::path path;
    std::string option, role;
    bool lock = true;
  };
  struct Lock {
    std::filesystem::path path;  // "<output>.lock"
    int fd = -1;
  };
  void release() noexcept;
  std::vector<Input> inputs_;
  std::vector<Output> outputs_;
  std::vector<Lock> locks_;
};

}  // namespace segmix::io
