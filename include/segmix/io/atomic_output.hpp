#pragma once
// AtomicOutput: write a result under a temporary name beside the target and rename it into place
// only when the writer says so. A run rejected before it starts leaves nothing behind; a run that
// fails midway can still publish what it computed (publish()) as a complete, valid file.
//
// Every write, flush, close and rename is checked (docs/output-safety.md): a full disk or an I/O
// error throws WriteError naming the file and the system's reason, the temporary is removed and
// the target keeps its previous contents. Nothing is ever reported as written that was not.

#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>

namespace segmix::io {

/// An output could not be written (disk full, I/O error, ...); what() is one line naming the file
/// and the reason. Nothing valid was kept under the output's name (exit status 4).
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A write failed after a run had published part of its results: the output named in what()
/// holds a valid file of what was computed before (exit status 3, as a numerical failure).
class PartialOutputError : public WriteError {
 public:
  using WriteError::WriteError;
};

/// The PartialOutputError of `error` when `target` holds `kept` `unit`s (e.g. 12 "output time")
/// published before it: "<error>; <target> keeps the 12 output times published before".
PartialOutputError partial_output(const WriteError& error, const std::filesystem::path& target,
                                  std::size_t kept, std::string_view unit);

/// "<what>: <strerror(errno)>" as a WriteError, for a failed system call on an output.
[[noreturn]] void throw_write_error(const std::string& what, int error_number);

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

  /// Rename the (closed) temporary file onto the target. Throws WriteError on failure.
  void publish();

  /// Publish a copy of the temporary file (flushed by the caller, still open for writing) onto
  /// the target, atomically: a reader of the target sees the previous copy or this one, never
  /// a half-written file. A long run calls it at each output interval, so its file can be read
  /// while it goes and a killed run leaves every interval it completed. Throws WriteError (the
  /// target keeps the previous copy).
  void publish_copy() const;

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool published_ = false;
};

/// Write the concatenation of `parts` to `target` atomically (AtomicOutput), checking every
/// write and the close: the text and binary outputs (CSV, XDMF, VTP, PVD) go through here.
void publish_bytes(const std::filesystem::path& target,
                   std::initializer_list<std::string_view> parts);

/// Check that `target` can be written (its directory exists and is writable) before a run
/// starts, so a typo in -o fails at once rather than after the computation. Throws InputError
/// naming `option` (e.g. "-o"). OutputGuard (output_guard.hpp) calls it for every output.
void check_output_path(const std::filesystem::path& target, const char* option);

}  // namespace segmix::io
