#pragma once
// AtomicOutput: write a result under a temporary name beside the target and rename it into place
// only when the writer says so. A run rejected before it starts leaves nothing behind; a run that
// fails midway can still publish what it computed (publish()) as a complete, valid file.

#include <filesystem>

namespace segmix::io {

class AtomicOutput {
 public:
  /// Reserve `target`; nothing is created until the caller opens temporary_path().
  explicit AtomicOutput(std::filesystem::path target);
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  AtomicOutput(AtomicOutput&&) noexcept;
  AtomicOutput& operator=(AtomicOutput&&) noexcept;
  /// Removes the temporary file unless publish() was called.
  ~AtomicOutput();

  const std::filesystem::path& target() const noexcept { return target_; }
  /// "<target>.partial-<pid>" in the same directory (so the rename is atomic on POSIX).
  const std::filesystem::path& temporary_path() const noexcept { return temporary_; }

  /// Rename the (closed) temporary file onto the target. Throws std::runtime_error on failure.
  void publish();

  /// Publish a copy of the temporary file (flushed by the caller, still open for writing) onto
  /// the target, atomically: a reader of the target sees the previous copy or this one, never
  /// a half-written file. A long run calls it at each output interval, so its file can be read
  /// while it goes and a killed run leaves every interval it completed.
  void publish_copy() const;

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool published_ = false;
};

/// Check that `target` can be written (its directory exists and is writable) before a run
/// starts, so a typo in -o fails at once rather than after the computation. Throws InputError
/// naming `option` (e.g. "-o").
void check_output_path(const std::filesystem::path& target, const char* option);

}  // namespace segmix::io
