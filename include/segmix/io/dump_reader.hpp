#pragma once
// Readers of the text outputs of LAMMPS and LIGGGHTS runs (docs/scale.md):
//   `dump custom` frames: ITEM: TIMESTEP / NUMBER OF ATOMS / BOX BOUNDS / ATOMS <columns>, with
//     at least id, type, radius or diameter, x y z (or xu yu zu), vx vy vz; ix iy iz when present
//     (both engines write this layout; LIGGGHTS usually in another column order);
//   series written by `fix print` (a "# name name ..." title) or `fix ave/time` ("# TimeStep
//     v_name ..."): columns named by the last comment line before the data, prefixes v_/c_/f_
//     dropped, TimeStep read as step;
//   `fix ave/chunk` profiles with the columns of segmix's deck (v_volume_rising v_volume mass
//     v_momentum_x), giving c = volume_rising / volume and u_x = momentum_x / mass.
// Every malformed input (unknown column layout, a number that does not parse, a truncated frame,
// a type missing from the type map) throws config::InputError with source "FILE:LINE", which
// the command line reports with exit status 2.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "segmix/io/dem_source.hpp"

namespace segmix::io {

/// Which species each engine type stands for. Text form "TYPE=SPECIES,..." with ranges
/// "1-16=0,17-32=1"; SPECIES is 0 (sinking) or 1 (rising).
class TypeMap {
 public:
  TypeMap() = default;
  /// Parse the text form; `source` names where it came from in messages ("--type-map").
  static TypeMap parse(std::string_view text, const std::string& source);
  void set(int type, int species) { species_[type] = species; }
  /// The species of `type`, or -1 when the map does not hold it.
  int species(int type) const;
  std::string to_string() const;

 private:
  std::map<int, int> species_;
};

/// Streams the frames of one dump file.
class DumpReader {
 public:
  DumpReader(std::filesystem::path file, TypeMap types);
  /// Read the next frame; false at the end of the file. Throws config::InputError.
  bool next(DemFrame& frame);
  const std::filesystem::path& path() const noexcept { return file_; }
  /// "FILE:LINE" of the ITEM: TIMESTEP line of the frame last read.
  std::string frame_location() const;

 private:
  bool next_line(std::string& line);
  [[noreturn]] void fail(const std::string& reason) const;

  std::filesystem::path file_;
  TypeMap types_;
  std::ifstream in_;
  std::int64_t line_no_ = 0;
  std::int64_t frame_line_ = 0;  // line of the last frame's ITEM: TIMESTEP
  std::int64_t frames_ = 0;
};

/// A series file (see the header comment). Throws config::InputError.
DemSeries read_series(const std::filesystem::path& file);

/// A `fix ave/chunk` file of segmix's deck (see the header comment). Throws config::InputError.
DemProfiles read_chunk_profiles(const std::filesystem::path& file);

/// A run given as dump files (read in order) and its optional series and profile files. With
/// dt > 0 each frame's time is step * dt.
class DumpSource final : public DemSource {
 public:
  DumpSource(std::vector<std::filesystem::path> dumps, TypeMap types,
             std::optional<std::filesystem::path> series_file,
             std::optional<std::filesystem::path> profile_file, double dt = 0.0);
  bool next(DemFrame& frame) override;
  const DemSeries& series() const override { return series_; }
  const DemProfiles& profiles() const override { return profiles_; }
  std::string describe() const override;
  std::string where() const override;

 private:
  std::vector<std::filesystem::path> dumps_;
  TypeMap types_;
  std::size_t current_ = 0;
  std::unique_ptr<DumpReader> reader_;
  std::string last_frame_;  // frame_location() of the last frame read
  DemSeries series_;
  DemProfiles profiles_;
  double dt_ = 0.0;
};

}  // namespace segmix::io
