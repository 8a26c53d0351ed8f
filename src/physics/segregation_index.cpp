// yR from the moments of c (include/segmix/physics/segregation_index.hpp):
//   yR = (m1/m0 - h/2) / (h/4),  m0 = sum c,  m1 = sum y c.
#include "segmix/physics/segregation_index.hpp"

#include <limits>

namespace segmix::physics {

double segregation_index(const RisingMoments& m, double h) {
  if (!(m.m0 > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (m.m1 / m.m0 - 0.5 * h) / (0.25 * h);
}

}  // namespace segmix::physics
