#include "segmix/io/atomic_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "segmix/config/input_error.hpp"

namespace segmix::io {

void throw_write_error(const std::string& what, int error_number) {
  throw WriteError(fmt::format("{}: {}", what, std::strerror(error_number)));
}

PartialOutputError partial_output(const WriteError& error, const std::filesystem::path& target,
                                  std::size_t kept, std::string_view unit) {
  return PartialOutputError(fmt::format("{}; {} keeps the {} {}{} published before", error.what(),
                                        target.string(), kept, unit, kept == 1 ? "" : "s"));
}

AtomicOutput::AtomicOutput(std::filesystem::path target)
    : target_(std::move(target)),
      temporary_(target_.string() + fmt::format(".partial-{}", static_cast<long>(::getpid()))) {}

AtomicOutput::AtomicOutput(AtomicOutput&& o) noexcept
    : target_(std::move(o.target_)), temporary_(std::move(o.temporary_)), published_(o.published_) {
  o.published_ = true;  // the moved-from object owns nothing
}

AtomicOutput& AtomicOutput::operator=(AtomicOutput&& o) noexcept {
  if (this != &o) {
    if (!published_) {
      std::error_code ec;
      std::filesystem::remove(temporary_, ec);
    }
    target_ = std::move(o.target_);
    temporary_ = std::move(o.temporary_);
    published_ = o.published_;
    o.published_ = true;
  }
  return *this;
}

AtomicOutput::~AtomicOutput() {
  if (!published_) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void AtomicOutput::publish() {
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) {
    throw WriteError(fmt::format("cannot move {} to {}: {}", temporary_.string(), target_.string(),
                                 ec.message()));
  }
  published_ = true;
}

void AtomicOutput::publish_copy() const {
  const std::filesystem::path staging = temporary_.string() + ".copy";
  std::error_code ec;
  std::filesystem::copy_file(temporary_, staging, std::filesystem::copy_options::overwrite_existing,
                             ec);
  if (!ec) std::filesystem::rename(staging, target_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(staging, ignored);
    throw WriteError(fmt::format("cannot publish {} as {}: {}", temporary_.string(),
                                 target_.string(), ec.message()));
  }
}

void publish_bytes(const std::filesystem::path& target,
                   std::initializer_list<std::string_view> parts) {
  AtomicOutput out(target);
  const std::string name = out.temporary_path().string();
  const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_write_error("cannot create " + name, errno);
  for (std::string_view part : parts) {
    while (!part.empty()) {
      const ssize_t n = ::write(fd, part.data(), part.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int e = n < 0 ? errno : EIO;
        ::close(fd);
        throw_write_error("cannot write " + name, e);
      }
      part.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  // A network file system may report a full disk only when the file is closed.
  if (::close(fd) != 0) throw_write_error("cannot write " + name, errno);
  out.publish();
}

void check_output_path(const std::filesystem::path& target, const char* option) {
  const auto dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw config::InputError(option, target.string(),
                             fmt::format("directory {} does not exist", dir.string()));
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw config::InputError(option, target.string(),
                             fmt::format("directory {} is not writable", dir.string()));
  }
  if (std::filesystem::is_directory(target, ec)) {
    throw config::InputError(option, target.string(), "is a directory, not a file name");
  }
}

}  // namespace segmix::io
