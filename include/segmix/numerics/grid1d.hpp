#pragma once
// Uniform cell-centred grid on [0, h]: cell i covers [i dy, (i+1) dy], centre (i + 1/2) dy.

#include <cstddef>
#include <vector>

namespace segmix::numerics {

struct Grid1D {
  std::size_t cells = 0;  // -, number of cells, >= 3
  double height = 0.0;    // m, domain [0, height]

  double dy() const { return height / static_cast<double>(cells); }
  double center(std::size_t i) const { return (static_cast<double>(i) + 0.5) * dy(); }
  double face(std::size_t i) const { return static_cast<double>(i) * dy(); }  // i = 0..cells
  std::vector<double> centers() const;
};

}  // namespace segmix::numerics
