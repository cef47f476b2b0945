#include "sample/hex_lattice.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "sample/bonding.hpp"

namespace ddem {
namespace {

// Tolerance relative to R: neighbour gaps are O(1e-16) R (round-off of the centre coordinates),
// the next shell is at a gap of (2 sqrt(3) - 2) R, so anything between works.
constexpr double kGapTolerance = 1e-6;

}  // namespace

std::string_view hex_periodicity_name(HexPeriodicity p) {
  switch (p) {
    case HexPeriodicity::xy:
      return "xy";
    case HexPeriodicity::y_only:
      return "y_only";
  }
  return "unknown";
}

std::optional<HexPeriodicity> parse_hex_periodicity(std::string_view name) {
  for (HexPeriodicity p : {HexPeriodicity::xy, HexPeriodicity::y_only})
    if (hex_periodicity_name(p) == name) return p;
  return std::nullopt;
}

std::array<std::string_view, 2> hex_periodicity_names() {
  return {hex_periodicity_name(HexPeriodicity::xy), hex_periodicity_name(HexPeriodicity::y_only)};
}

Sample make_hex_lattice(const HexLatticeParams& p) {
  const bool px = p.periodicity == HexPeriodicity::xy;
  std::vector<Problem> problems;
  if (!(p.radius > 0 && std::isfinite(p.radius)))
    problems.push_back({"radius", format_number(p.radius), "must be > 0"});
  if (p.nx < (px ? 3 : 1))
    problems.push_back({"nx", std::to_string(p.nx), std::string("must be >= ") + (px ? "3 when periodic in x" : "1")});
  if (p.ny < 4 || p.ny % 2 != 0)
    problems.push_back({"ny", std::to_string(p.ny), "must be even and >= 4 (periodic in y)"});
  if (problems.empty() && static_cast<double>(p.nx) * p.ny > static_cast<double>(kMaxParticles))
    problems.push_back({"nx x ny", std::to_string(p.nx) + " x " + std::to_string(p.ny),
                        "more than the " + std::to_string(kMaxParticles) + " particles a sample may have"});
  throw_if_any(problems);

  const double R = p.radius;
  const double dy = std::sqrt(3.0) * R;
  Sample s;
  s.box.xlo = 0;
  s.box.xhi = px ? 2 * R * p.nx : 2 * R * p.nx + R;
  s.box.ylo = 0;
  s.box.yhi = dy * p.ny;
  s.box.periodic_x = px;
  s.box.periodic_y = true;
  const std::size_t n = static_cast<std::size_t>(p.nx) * static_cast<std::size_t>(p.ny);
  s.x.reserve(n);
  s.y.reserve(n);
  s.r.assign(n, R);
  const double x0 = px ? 0.5 * R : R;
  for (int j = 0; j < p.ny; ++j) {
    for (int i = 0; i < p.nx; ++i) {
      s.x.push_back(x0 + 2 * R * i + (j % 2) * R);
      s.y.push_back(dy * (j + 0.5));
    }
  }
  std::ostringstream os;
  os.precision(17);
  os << "hex_lattice radius=" << R << " nx=" << p.nx << " ny=" << p.ny
     << " periodic=" << hex_periodicity_name(p.periodicity);
  s.origin = os.str();
  make_bonds(s, kGapTolerance * R);
  return s;
}

}  // namespace ddem
