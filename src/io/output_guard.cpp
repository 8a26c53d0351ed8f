#include "segmix/io/output_guard.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <system_error>

#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"

namespace segmix::io {

namespace fs = std::filesystem;

ResultFiles result_files(const fs::path& given) {
  ResultFiles r{given, given};
  if (given.extension() == ".xmf")
    r.h5.replace_extension(".h5");
  else
    r.xmf.replace_extension(".xmf");
  return r;
}

namespace {

// What a path names, following symlinks: its (device, inode) when it exists.
std::optional<std::pair<dev_t, ino_t>> identity(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return std::nullopt;
  return std::pair{st.st_dev, st.st_ino};
}

// The absolute path with every symlink of its existing part resolved.
fs::path canonical_name(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

// "a character device" etc. for a path that exists and is not a regular file; "" otherwise.
std::string non_regular_kind(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  if (S_ISDIR(st.st_mode)) return "a directory";
  return "not a regular file";
}

}  // namespace

bool same_file(const fs::path& a, const fs::path& b) {
  const auto ia = identity(a), ib = identity(b);
  if (ia && ib) return *ia == *ib;
  return canonical_name(a) == canonical_name(b);
}

OutputGuard::OutputGuard(OutputGuard&& o) noexcept
    : inputs_(std::move(o.inputs_)), outputs_(std::move(o.outputs_)), locks_(std::move(o.locks_)) {
  o.locks_.clear();
}

OutputGuard& OutputGuard::operator=(OutputGuard&& o) noexcept {
  if (this != &o) {
    release();
    inputs_ = std::move(o.inputs_);
    outputs_ = std::move(o.outputs_);
    locks_ = std::move(o.locks_);
    o.locks_.clear();
  }
  return *this;
}

OutputGuard::~OutputGuard() { release(); }

void OutputGuard::release() noexcept {
  // Unlink while still holding the lock: a run that opened the old file and gets the lock after
  // us sees that the name now points elsewhere (or nowhere) and starts over (check_and_lock).
  for (auto it = locks_.rbegin(); it != locks_.rend(); ++it) {
    ::unlink(it->path.c_str());
    ::close(it->fd);
  }
  locks_.clear();
}

void OutputGuard::input(const fs::path& path, std::string what) {
  inputs_.push_back({path, std::move(what)});
}

void OutputGuard::output(const fs::path& path, std::string option, std::string role, bool lock) {
  outputs_.push_back({path, std::move(option), std::move(role), lock});
}

fs::path OutputGuard::result_output(const fs::path& given, std::string option) {
  const ResultFiles r = result_files(given);
  const bool xmf_given = r.xmf == given;
  output(r.h5, option,
         xmf_given ? fmt::format("the HDF5 file of {} {}", option, given.string()) : "");
  output(r.xmf, option,
         xmf_given ? "" : fmt::format("the XDMF file beside {} {}", option, given.string()));
  return r.h5;
}

void OutputGuard::data_output(const fs::path& given, std::string option) {
  if (given.extension() == ".xmf") {
    throw config::InputError(option, given.string(),
                             "names an XDMF file, but this command writes HDF5 only (no XDMF); "
                             "give the HDF5 file's name (e.g. F.h5)");
  }
  output(given, std::move(option));
}

namespace {

// Take the lock of `output` (option names it in messages); throws InputError if another process
// holds it.
int take_lock(const fs::path& lock_path, const std::string& option, const fs::path& output) {
  for (;;) {
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw config::InputError(option, output.string(),
                               fmt::format("cannot create the lock file {}: {}", lock_path.string(),
                                           std::strerror(errno)));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (e != EWOULDBLOCK) {
        throw config::InputError(
            option, output.string(),
            fmt::format("cannot lock {}: {}", lock_path.string(), std::strerror(e)));
      }
      const long pid = n > 0 ? std::strtol(buf, nullptr, 10) : 0;
      throw config::InputError(
          option, output.string(),
          pid > 0 ? fmt::format("output {} is in use by process {}", output.string(), pid)
                  : fmt::format("output {} is in use by another process", output.string()));
    }
    // The previous owner may have removed the file between our open and our lock: then we hold
    // a lock on a file nobody else will see; start over on the name as it is now.
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) == 0 && ::stat(lock_path.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
      const std::string pid = fmt::format("{}\n", static_cast<long>(::getpid()));
      // The process id is a courtesy for the message above; the lock works without it.
      if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, pid.data(), pid.size(), 0);
      return fd;
    }
    ::close(fd);
  }
}

}  // namespace

void OutputGuard::check_and_lock(bool lock) {
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Output& o = outputs_[i];
    const std::string name = o.path.string();
    auto refuse = [&](const std::string& reason) {
      throw config::InputError(o.option, name, o.role.empty() ? reason : o.role + " " + reason);
    };
    if (const std::string kind = non_regular_kind(o.path); !kind.empty())
      refuse(
          fmt::format("is {}, not a regular file (segmix replaces an output by renaming a new "
                      "file onto it); give a file name",
                      kind));
    check_output_path(o.path, o.option.c_str());
    for (const Input& in : inputs_) {
      if (same_file(o.path, in.path))
        refuse(fmt::format("is {} ({}), an input of this command; give the output another name",
                           in.what, in.path.string()));
    }
    for (std::size_t j = 0; j < i; ++j) {
      const Output& p = outputs_[j];
      if (!same_file(o.path, p.path)) continue;
      refuse(fmt::format("is also {}; give each output its own file",
                         p.role.empty() ? fmt::format("the output of {}", p.option) : p.role));
    }
  }
  if (!lock) return;
  try {
    for (const Output& o : outputs_) {
      if (!o.lock) continue;
      const fs::path lock_path = o.path.string() + ".lock";
      locks_.push_back({lock_path, take_lock(lock_path, o.option, o.path)});
    }
  } catch (...) {
    release();
    throw;
  }
}

}  // namespace segmix::io
