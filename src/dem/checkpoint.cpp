// DEM checkpoints (include/segmix/dem/checkpoint.hpp, docs/dem.md section 5): the /run group
// (format, version, provenance, case origin), the version check, and the atomic publication;
// every other group is written and read by the state's owner (ShearCell::write_checkpoint).
#include "segmix/dem/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_group.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::dem {

namespace {

// The /run attribute "format" of every checkpoint.
constexpr const char* kFormat = "segmix DEM checkpoint";
// The first 8 bytes of the binary checkpoints of versions 1 to 5, followed by a u32 version.
constexpr std::array<char, 8> kBinaryMagic = {'S', 'G', 'M', 'X', 'D', 'E', 'M', '\0'};

[[noreturn]] void refuse_version(const std::string& source, std::int64_t found,
                                 std::string_view kind) {
  throw config::InputError(
      source, "",
      fmt::format("checkpoint version {} was written by another segmix{}; this build reads "
                  "versions {} to {} only: finish the run with the segmix that wrote it, or run "
                  "the case again from its file (segmix dem CASE) with this one",
                  found, kind, kOldestReadableVersion, kCheckpointVersion));
}

/// The version of a binary checkpoint (versions 1-5), if `path` is one.
std::optional<std::uint32_t> binary_version(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::array<char, 12> head{};
  if (!in.read(head.data(), head.size())) return std::nullopt;
  if (std::memcmp(head.data(), kBinaryMagic.data(), kBinaryMagic.size()) != 0) return std::nullopt;
  std::uint32_t version = 0;  // little-endian, as written on the x86-64 and arm64 hosts
  std::memcpy(&version, head.data() + 8, 4);
  return version;
}

/// Open a checkpoint for reading: refused (InputError) unless it is a checkpoint of version
/// kOldestReadableVersion to kCheckpointVersion.
io::H5StateFile open_checkpoint(const std::filesystem::path& path) {
  const std::string src = path.string();
  if (const auto v = binary_version(path)) refuse_version(src, *v, " (a binary checkpoint)");
  io::H5StateFile file = io::H5StateFile::open(path);
  const io::H5Group& root = file.root();
  if (!root.has("run"))
    throw config::InputError(src, "", "not a segmix DEM checkpoint (an HDF5 file without /run)");
  const io::H5Group run = root.group("run");
  if (run.read_text("format") != kFormat)
    run.fail("format", fmt::format("is not \"{}\": not a segmix DEM checkpoint", kFormat));
  const std::int64_t version = run.read_scalar_int64("version", "1");
  if (version < kOldestReadableVersion || version > kCheckpointVersion)
    refuse_version(src, version, "");
  return file;
}

void fsync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0)
    io::throw_write_error("cannot open checkpoint " + path.string() + " to sync it", errno);
  int error_number = ::fsync(fd) == 0 ? 0 : errno;
  if (::close(fd) != 0 && error_number == 0) error_number = errno;
  if (error_number != 0)
    io::throw_write_error("cannot write checkpoint " + path.string(), error_number);
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const ShearCell& cell,
                      const CaseOrigin& origin) {
  io::AtomicOutput out(path);
  {
    io::H5StateFile file = io::H5StateFile::create(out.temporary_path());
    {
      const io::H5Group run = file.root().create_group("run");
      run.write_text("format", kFormat);
      run.write_scalar("version", static_cast<std::int64_t>(kCheckpointVersion), "1");
      const auto software = io::provenance_json();
      run.write_text("segmix_version", software.value("segmix_version", "unknown"));
      run.write_text("segmix_commit", software.value("segmix_commit", "unknown"));
      run.write_texts("case", std::vector<std::string>{origin.text});
      run.describe("case", "TOML text of the case the run started from");
      run.write_text("case_source", origin.source);
      run.write_texts("overrides", origin.overrides);
      run.describe("overrides", "--set overrides on top of the case, in order");
    }
    cell.write_checkpoint(file.root());
    file.close();  // closes the file and writes its header (size, checksum)
  }
  fsync_file(out.temporary_path());
  out.publish();
}

CaseOrigin read_checkpoint_origin(const std::filesystem::path& path) {
  const io::H5StateFile file = open_checkpoint(path);
  const io::H5Group run = file.root().group("run");
  CaseOrigin o;
  const auto text = run.read_texts("case");
  if (text.size() != 1) run.fail("case", "does not hold one text");
  o.text = text[0];
  o.source = run.read_text("case_source");
  o.overrides = run.read_texts("overrides");
  return o;
}

void restore_checkpoint(const std::filesystem::path& path, ShearCell& cell) {
  const io::H5StateFile file = open_checkpoint(path);
  cell.read_checkpoint(file.root());
}

ShearCell restore_shear_cell(const std::filesystem::path& path, const config::Case& c,
                             const DemParams& d) {
  const io::H5StateFile file = open_checkpoint(path);
  return ShearCell(c, d, file.root());
}

}  // namespace segmix::dem
