// The 2D velocity-file reader (numerics2d::velocity_of, velocity.kind = "file"): cell values
// u[j][i] from CSV (rows of nx values, bottom row j = 0 first) or HDF5 (/u, /v of shape
// [ny, nx]), each face the mean of its two cells, u_face = (u[j][i-1] + u[j][i]) / 2.
// Regression tests of the inputs the fuzz targets (fuzz/fuzz_velocity_*.cpp) found accepted
// with a non-finite face velocity: trailing text after a number ("0&1" read as 0), NaN cells,
// and cells so large that the mean of two overflows. Each is now an InputError with this exact
// message; valid files (CRLF line ends included) still give the exact face means.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "segmix/config/input_error.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"
#include "support_2d.hpp"

using namespace segmix;

namespace {

// A 4 x 3 (cells_x x cells) walled grid, velocity.file replaced by `file`.
numerics2d::Case2D case_reading(const std::filesystem::path& file) {
  auto c =
      test2d::make_case_2d({"numerics.cells=3", "numerics.cells_x=4", "numerics.x_boundary=walled",
                            "velocity.kind=file", "velocity.file=" + file.filename().string()});
  c.velocity.file = file;
  return c;
}

std::filesystem::path scratch_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("segmix-velocity-file-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::filesystem::path write_text(const std::string& name, const std::string& text) {
  const auto path = scratch_file(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string message_reading(const std::filesystem::path& file) {
  const auto c = case_reading(file);
  try {
    numerics2d::velocity_of(c, numerics2d::grid_of(c));
  } catch (const config::InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string expected(const std::filesystem::path& file, const std::string& reason) {
  return "<built-in default case>: velocity.file: " + file.string() + ": " + reason;
}

}  // namespace

TEST(VelocityFile, CsvFaceIsTheMeanOfItsCellsWithCrlfLineEnds) {
  const auto file = write_text("crlf.csv", "# u\r\n0,1,2,3\r\n4,5,6,7\r\n8,9,10,11.5\r\n");
  const auto c = case_reading(file);
  const auto grid = numerics2d::grid_of(c);
  const auto u = numerics2d::velocity_of(c, grid);
  EXPECT_EQ(u.u(1, 0), 0.5);    // (0 + 1) / 2
  EXPECT_EQ(u.u(3, 2), 10.75);  // (10 + 11.5) / 2
  EXPECT_EQ(u.u(0, 1), 4.0);    // walled x: the wall face takes its one cell
  EXPECT_EQ(u.v(2, 1), 0.0);    // no v in a CSV file
}

TEST(VelocityFile, CsvTextAfterANumberIsRejected) {
  // Reduced from the fuzz input "0,0&1,+2,NaN0.d...": stod read "0&1" as 0.
  const auto file = write_text("trailing.csv", "0,0&1,+2,3\n1,1,1,1\n2,2,2,2\n");
  EXPECT_EQ(message_reading(file), expected(file, "row 1: '0&1' is not a number"));
}

TEST(VelocityFile, CsvNanCellIsRejected) {
  const auto file = write_text("nan.csv", "0,0,0,0\n1,1,nan,1\n2,2,2,2\n");
  EXPECT_EQ(message_reading(file),
            expected(file,
                     "u[1, 2] = nan must be finite and at most 8.988465674311579e+307 m/s "
                     "in magnitude (a face takes the mean of its two cells)"));
}

TEST(VelocityFile, Hdf5CellsWhoseMeanOverflowsAreRejected) {
  // The fuzz input had /u up to 9.9e307: two such neighbours average to +inf.
  const auto file = scratch_file("huge.h5");
  std::vector<double> u(12, 1.0);
  u[10] = u[11] = 1e308;
  {
    io::H5Writer h5(file);
    h5.write("/u", u, {3, 4});
  }
  EXPECT_EQ(message_reading(file),
            expected(file,
                     "/u[2, 2] = 1e+308 must be finite and at most 8.988465674311579e+307 "
                     "m/s in magnitude (a face takes the mean of its two cells)"));
  // The largest accepted speed keeps the face mean finite.
  u[10] = u[11] = 0.5 * std::numeric_limits<double>::max();
  std::filesystem::remove(file);
  {
    io::H5Writer h5(file);
    h5.write("/u", u, {3, 4});
  }
  const auto c = case_reading(file);
  EXPECT_EQ(numerics2d::velocity_of(c, numerics2d::grid_of(c)).u(3, 2), u[10]);
}

TEST(VelocityFile, Hdf5NameThatIsNoDatasetIsRejected) {
  // A group /u, then a soft link /u to a name that does not exist: both pass H5Lexists, and
  // H5Dopen2 fails (the reader used to go on and report "/u has rank -1").
  const auto file = scratch_file("not_a_dataset.h5");
  for (const bool dangling : {false, true}) {
    std::filesystem::remove(file);
    {
      const io::H5Handle h5(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                            H5Fclose);
      if (dangling) {
        ASSERT_GE(H5Lcreate_soft("/nowhere", h5.get(), "/u", H5P_DEFAULT, H5P_DEFAULT), 0);
      } else {
        const io::H5Handle group(H5Gcreate2(h5.get(), "/u", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                 H5Gclose);
        ASSERT_GE(group.get(), 0);
      }
    }
    EXPECT_EQ(message_reading(file), expected(file, "/u is not a dataset")) << dangling;
  }
}
