#include "sample/bonding.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "sample/cell_grid.hpp"

namespace ddem {
namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void check_preconditions(const Sample& s, double tol) {
  std::vector<Problem> problems;
  const Box& b = s.box;
  if (s.x.size() != s.r.size() || s.y.size() != s.r.size()) {
    throw InputError(Problem{"", "", "x, y, r have different lengths"});
  }
  double rmax = 0;
  std::size_t bad_r = 0;
  for (double r : s.r) {
    if (!(r > 0 && std::isfinite(r))) ++bad_r;
    rmax = std::max(rmax, r);
  }
  if (bad_r > 0)
    problems.push_back({"r", "", std::to_string(bad_r) + " radii are not finite and > 0"});
  if (!std::isfinite(tol) || (s.size() > 0 && !(2 * rmax + tol > 0)))
    problems.push_back({"gap_tolerance", fmt(tol), "must be finite with 2 rmax + gap_tolerance > 0"});
  const double need = 2 * (2 * rmax + tol);
  auto check_axis = [&](bool periodic, double lo, double hi, const std::vector<double>& c,
                        const char* axis) {
    if (!periodic) return;
    if (!(hi - lo > need))
      problems.push_back({std::string("box/l") + axis, fmt(hi - lo),
                          "a periodic length must exceed 2 (2 rmax + gap_tolerance) = " + fmt(need) +
                              " so the bonding image is unique"});
    std::size_t outside = 0, first = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (!(c[i] >= lo && c[i] < hi) && outside++ == 0) first = i;
    if (outside > 0)
      problems.push_back({axis, "", std::to_string(outside) + " centres have " + axis + " outside [" + fmt(lo) +
                                        ", " + fmt(hi) + ") on a periodic axis (first: particle " +
                                        std::to_string(first) + "); wrap them first"});
  };
  check_axis(b.periodic_x, b.xlo, b.xhi, s.x, "x");
  check_axis(b.periodic_y, b.ylo, b.yhi, s.y, "y");
  throw_if_any(problems);
}

}  // namespace

void make_bonds(Sample& s, double gap_tolerance) {
  check_preconditions(s, gap_tolerance);
  s.bonds.clear();
  const std::size_t n = s.size();
  if (n == 0) return;
  const double rmax = *std::max_element(s.r.begin(), s.r.end());
  const detail::CellGrid grid(s.box, 2 * rmax + gap_tolerance, s.x, s.y);
  const double lx = s.box.lx(), ly = s.box.ly();
  const bool px = s.box.periodic_x, py = s.box.periodic_y;

  s.bonds.reserve(3 * n);
  std::vector<Bond> row;  // bonds of particle i, sorted by j before they are appended
  for (std::size_t i = 0; i < n; ++i) {
    row.clear();
    const double xi = s.x[i], yi = s.y[i], ri = s.r[i];
    grid.for_each_candidate(i, [&](std::size_t j) {
      Bond b;
      b.i = static_cast<std::int32_t>(i);
      b.j = static_cast<std::int32_t>(j);
      if (px) b.img_x = static_cast<std::int8_t>(detail::nearest_image(s.x[j] - xi, lx));
      if (py) b.img_y = static_cast<std::int8_t>(detail::nearest_image(s.y[j] - yi, ly));
      double dx, dy;
      reference_branch(s, b, dx, dy);  // the same arithmetic every later check uses
      const double reach = ri + s.r[j] + gap_tolerance;
      const double d2 = dx * dx + dy * dy;
      if (d2 >= reach * reach) return;  // cheap reject before the square root
      const double d = std::sqrt(d2);
      if (!(d - ri - s.r[j] < gap_tolerance)) return;  // the rule exactly as documented
      b.r0 = d;
      row.push_back(b);
    });
    std::sort(row.begin(), row.end(), [](const Bond& a, const Bond& b) { return a.j < b.j; });
    s.bonds.insert(s.bonds.end(), row.begin(), row.end());
  }
}

}  // namespace ddem
