// yR from the moments of c (include/segmix/physics/segregation_index.hpp):
//   yR = (m1/m0 - h/2) / (h/4),  m0 = sum c,  m1 = sum y c.
#include "segmix/physics/segregation_index.hpp"

#include <limits>

namespace segmix::physics {

double segregation_index(const RisingMoments& m, double h) { return segregation_index(m, 0.0, h); }

double segregation_index(const RisingMoments& m, double y0, double y1) {
  if (!(m.m0 > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double length = y1 - y0;
  return (m.m1 / m.m0 - (y0 + 0.5 * length)) / (0.25 * length);
}

}  // namespace segmix::physics
