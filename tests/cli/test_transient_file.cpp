// io::TransientFile's publication of a long run (io/transient_file.hpp): a row is copied to the
// target when it is the first, when the rows since the last copy grow the file by at least
// kPublishGrowth = 10 % of the published size, or when at least kPublishAfter = 1 s (and ten
// copy durations) have passed. So the bytes copied over N rows stay linear in N instead of
// N^2/2 rows' worth: with the growth rule alone, the published sizes grow geometrically and
// there are about ln(N)/ln(1.1) copies; the time rule adds at most one copy per second of the
// test. The count asserted: copies <= 1 + log(N)/log(1.1) + 8 (the fixed header and the
// chunking make the first rows' growth uneven) + the seconds the appends took; before this
// rule every row was copied (N copies). A copy the target holds is always a whole file: read
// mid-run it has as many times as profile rows, and they are the first rows appended.
#include <gtest/gtest.h>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <vector>

#include "../support/h5_read.hpp"
#include "cli_support.hpp"
#include "segmix/io/transient_file.hpp"

using namespace segmix;

using test_support::h5_rows;

TEST(TransientFile, LongRunIsPublishedInLinearlyManyCopiesEachAWholeFile) {
  const auto dir = test_support::scratch_dir();
  const auto path = dir / "long.h5";
  const std::size_t cells = 200, rows = 3000;
  io::TransientFile file(path, "run", "[mixture]\nkind = \"size\"\n",
                         {io::uniform_edges(cells, 0.025), std::nullopt});
  std::vector<double> c(cells, 0.5);
  const auto start = std::chrono::steady_clock::now();
  hsize_t seen_before = 0;
  for (std::size_t k = 0; k < rows; ++k) {
    c[0] = static_cast<double>(k);  // row k is recognisable
    file.append(0.01 * static_cast<double>(k), c, 0.5);
    if (k % 500 == 499) {
      // what a reader opening the target now finds: a whole file, its rows the first ones
      const hsize_t t_rows = h5_rows(path, "/series/t"), c_rows = h5_rows(path, "/profiles/c");
      EXPECT_EQ(t_rows, c_rows) << k;
      EXPECT_EQ(t_rows, file.published_rows()) << k;
      EXPECT_GE(t_rows, seen_before) << k;
      EXPECT_LE(t_rows, k + 1) << k;
      seen_before = t_rows;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double bound = 1.0 + std::log(static_cast<double>(rows)) / std::log(1.1) + 8.0 + seconds;
  std::printf("%zu rows: %zu copies in %.2f s (bound %.0f; every row would be %zu)\n", rows,
              file.publications(), seconds, bound, rows);
  EXPECT_LE(static_cast<double>(file.publications()), bound);
  EXPECT_GE(file.publications(), 2u);  // the first row, and growth since
  file.finish("complete", {});
  EXPECT_EQ(file.published_rows(), rows);
  EXPECT_EQ(h5_rows(path, "/series/t"), rows);
  EXPECT_EQ(h5_rows(path, "/profiles/c"), rows);
}
