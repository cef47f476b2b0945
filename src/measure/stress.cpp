#include "measure/stress.hpp"

#include <cmath>

namespace ddem {

double love_weber_area(const System& s) {
  // Walled axes keep their reference length: the sample has no cell vector there.
  const double ax = s.box.periodic_x ? s.a1x : s.box.lx();
  const double ay = s.box.periodic_x ? s.a1y : 0.0;
  const double bx = s.box.periodic_y ? s.a2x : 0.0;
  const double by = s.box.periodic_y ? s.a2y : s.box.ly();
  return std::abs(ax * by - ay * bx);
}

Stress2 average_stress(const System& s, double thickness) {
  double sxx = 0, syy = 0, sxy = 0, syx = 0;
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    double dx, dy;
    s.branch(b, dx, dy);
    const BondResponse f = s.evaluate_bond(b);  // force on i
    sxx += dx * f.fx;
    syy += dy * f.fy;
    sxy += dx * f.fy;
    syx += dy * f.fx;
  }
  const double scale = 1.0 / (love_weber_area(s) * thickness);
  return Stress2{sxx * scale, syy * scale, 0.5 * (sxy + syx) * scale};
}

Stress2 average_stress(const System& s) { return average_stress(s, s.thickness); }

}  // namespace ddem
