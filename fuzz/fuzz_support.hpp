#pragma once
// Shared pieces of the libFuzzer targets: the fuzz input as a file the reader under test opens,
// and the one check every target makes on what a reader accepts.
//
// Contract of every input reader: for any bytes it either returns a value that satisfies its
// documented post-conditions (checked by each target) or throws config::InputError. Any other
// exception, a sanitizer report or a failed post-condition is a finding.

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>

namespace segmix::fuzz {

/// A per-process file name with extension `ext` (readers dispatch on it) in the temporary
/// directory; the file, if any was written there, is removed when the object goes out of scope.
class ScratchPath {
 public:
  explicit ScratchPath(const std::string& ext)
      : path_(std::filesystem::temp_directory_path() /
              ("segmix-fuzz-" + std::to_string(::getpid()) + ext)) {}
  ScratchPath(const ScratchPath&) = delete;
  ScratchPath& operator=(const ScratchPath&) = delete;
  ~ScratchPath() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The fuzz input written, byte for byte, to a ScratchPath.
class InputFile {
 public:
  InputFile(const std::uint8_t* data, std::size_t size, const std::string& ext) : scratch_(ext) {
    std::ofstream out(path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  const std::filesystem::path& path() const { return scratch_.path(); }

 private:
  ScratchPath scratch_;
};

/// A post-condition the reader promised: abort (libFuzzer records the input) when it fails.
inline void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "segmix fuzz: accepted input violates: %s\n", what);
    std::abort();
  }
}

inline bool all_finite(std::span<const double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace segmix::fuzz
