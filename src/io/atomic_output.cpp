#include "segmix/io/atomic_output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <stdexcept>
#include <system_error>

#include "segmix/config/input_error.hpp"

namespace segmix::io {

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
    throw std::runtime_error(fmt::format("cannot move {} to {}: {}", temporary_.string(),
                                         target_.string(), ec.message()));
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
    throw std::runtime_error(fmt::format("cannot publish {} as {}: {}", temporary_.string(),
                                         target_.string(), ec.message()));
  }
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
