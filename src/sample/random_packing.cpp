#include "sample/random_packing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/random.hpp"
#include "sample/bonding.hpp"
#include "sample/cell_grid.hpp"

namespace ddem {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Verlet skin / rmin: on 2e4 discs, 0.3 / 1 / 2 rmin took 5.2 / 2.4 / 6.1 s (single runs: list
/// builds versus longer pair lists).
constexpr double kSkinRel = 1.0;

// FIRE 2.0 parameters (Guenole et al., Comput. Mater. Sci. 175 (2020) 109584, Table 1), time in
// units of sqrt(m / k). dt_max = 0.5 stays below the semi-implicit Euler limit 2 / omega_max for
// up to ~8 overlapping neighbours (Gershgorin: omega_max^2 <= 2 z k / m); FIRE's restarts
// handle the rare excess in the first, heavily overlapped iterations.
constexpr double kDtStart = 0.1, kDtMax = 0.5, kDtMin = 0.002;
constexpr double kFinc = 1.1, kFdec = 0.5, kAlphaStart = 0.25, kFalpha = 0.99;
constexpr int kNDelay = 20;


std::string fmt(double v) { return format_number(v); }

double wrap(double v, double lo, double hi) {
  const double L = hi - lo;
  double w = v - L * std::floor((v - lo) / L);
  if (w >= hi) w -= L;  // the product rounded up to hi
  if (w < lo) w = lo;   // ... and the correction went an ulp too far
  return w;
}

/// Renumbers particles for locality (band_order, sample.hpp; header step 6).
void spatial_sort(const Box& box, double band, std::vector<double>& x, std::vector<double>& y,
                  std::vector<double>& r) {
  const std::vector<std::size_t> order = band_order(box, band, x, y);
  permute(x, order);
  permute(y, order);
  permute(r, order);
}

/// Harmonic overlap energy minimiser (unit stiffness and masses; lengths in metres).
class OverlapRelaxation {
 public:
  OverlapRelaxation(const Box& box, std::vector<double>& x, std::vector<double>& y,
                    const std::vector<double>& r, double rmin)
      : box_(box),
        x_(x),
        y_(y),
        r_(r),
        rmin_(rmin),
        skin_(kSkinRel * rmin),
        rmax_(*std::max_element(r.begin(), r.end())) {}

  RandomPackingReport run(double tolerance, std::size_t max_iterations, const ProgressLine& progress) {
    const std::size_t n = r_.size();
    // Members, not locals: GCC 12 -O3 warns falsely (-Wfree-nonheap-object) on local vectors.
    vx_.assign(n, 0.0);
    vy_.assign(n, 0.0);
    fx_.assign(n, 0.0);
    fy_.assign(n, 0.0);
    auto& vx = vx_;
    auto& vy = vy_;
    auto& fx = fx_;
    auto& fy = fy_;
    RandomPackingReport rep;
    build();
    ++rep.rebuilds;
    double energy = forces(fx, fy);
    double residual = max_force(fx, fy) / rmin_;
    double dt = kDtStart, alpha = kAlphaStart;
    int n_pos = 0;
    std::size_t it = 0;
    while (!(residual < tolerance || energy == 0) && it < max_iterations) {
      ++it;
      if (progress && it % kProgressIterations == 0) {
        char line[160];
        std::snprintf(line, sizeof line, "FIRE iteration %zu: force residual %.2g, converged below %.2g",
                      it, residual, tolerance);
        progress(line);
      }
      double p = 0;
      for (std::size_t i = 0; i < n; ++i) p += fx[i] * vx[i] + fy[i] * vy[i];
      if (p > 0) {
        if (++n_pos > kNDelay) {
          dt = std::min(dt * kFinc, kDtMax);
          alpha *= kFalpha;
        }
      } else {
        n_pos = 0;
        if (it > static_cast<std::size_t>(kNDelay)) {  // FIRE 2.0's initial delay
          dt = std::max(dt * kFdec, kDtMin);
          alpha = kAlphaStart;
        }
        for (std::size_t i = 0; i < n; ++i) {  // step back half a step, stop
          x_[i] -= 0.5 * dt * vx[i];
          y_[i] -= 0.5 * dt * vy[i];
          vx[i] = vy[i] = 0;
        }
      }
      // Semi-implicit Euler with FIRE's velocity mixing.
      double vv = 0, ff = 0;
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] += dt * fx[i];
        vy[i] += dt * fy[i];
        vv += vx[i] * vx[i] + vy[i] * vy[i];
        ff += fx[i] * fx[i] + fy[i] * fy[i];
      }
      const double mix = ff > 0 ? alpha * std::sqrt(vv / ff) : 0;
      double moved = 0;
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] = (1 - alpha) * vx[i] + mix * fx[i];
        vy[i] = (1 - alpha) * vy[i] + mix * fy[i];
        x_[i] += dt * vx[i];
        y_[i] += dt * vy[i];
        const double ex = x_[i] - xref_[i], ey = y_[i] - yref_[i];
        moved = std::max(moved, ex * ex + ey * ey);
      }
      if (4 * moved > skin_ * skin_) {  // a disc moved more than skin/2: the list may miss pairs
        build();
        ++rep.rebuilds;
      }
      energy = forces(fx, fy);
      residual = max_force(fx, fy) / rmin_;
    }
    rep.iterations = it;
    rep.residual = residual;
    rep.converged = residual < tolerance || energy == 0;
    rep.overlap_energy = energy / (rmin_ * rmin_);
    return rep;
  }

 private:
  struct Pair {
    std::int32_t i, j;
    double sx, sy;  ///< image shift added to j
  };

  void build() {
    if (box_.periodic_x)
      for (double& v : x_) v = wrap(v, box_.xlo, box_.xhi);
    if (box_.periodic_y)
      for (double& v : y_) v = wrap(v, box_.ylo, box_.yhi);
    xref_ = x_;
    yref_ = y_;
    pairs_.clear();
    const detail::CellGrid grid(box_, 2 * rmax_ + skin_, x_, y_);
    const double lx = box_.lx(), ly = box_.ly();
    for (std::size_t i = 0; i < r_.size(); ++i) {
      grid.for_each_candidate(i, [&](std::size_t j) {
        const double sx = box_.periodic_x ? detail::nearest_image(x_[j] - x_[i], lx) * lx : 0.0;
        const double sy = box_.periodic_y ? detail::nearest_image(y_[j] - y_[i], ly) * ly : 0.0;
        const double dx = x_[j] + sx - x_[i], dy = y_[j] + sy - y_[i];
        const double reach = r_[i] + r_[j] + skin_;
        if (dx * dx + dy * dy < reach * reach)
          pairs_.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), sx, sy});
      });
    }
  }

  /// Forces -dU/dx into fx, fy; returns U (unit stiffness).
  double forces(std::vector<double>& fx, std::vector<double>& fy) const {
    std::fill(fx.begin(), fx.end(), 0.0);
    std::fill(fy.begin(), fy.end(), 0.0);
    double u = 0;
    for (const Pair& p : pairs_) {
      const double dx = x_[p.j] + p.sx - x_[p.i], dy = y_[p.j] + p.sy - y_[p.i];
      const double rr = r_[p.i] + r_[p.j];
      const double d2 = dx * dx + dy * dy;
      if (d2 >= rr * rr || d2 == 0) continue;  // coincident centres: no direction, skip once
      const double d = std::sqrt(d2);
      const double delta = rr - d;
      const double s = delta / d;
      fx[p.i] -= s * dx;
      fy[p.i] -= s * dy;
      fx[p.j] += s * dx;
      fy[p.j] += s * dy;
      u += 0.5 * delta * delta;
    }
    auto walls = [&](const std::vector<double>& c, std::vector<double>& f, double lo, double hi) {
      for (std::size_t i = 0; i < c.size(); ++i) {
        const double a = r_[i] - (c[i] - lo), b = r_[i] - (hi - c[i]);
        if (a > 0) {
          f[i] += a;
          u += 0.5 * a * a;
        }
        if (b > 0) {
          f[i] -= b;
          u += 0.5 * b * b;
        }
      }
    };
    if (!box_.periodic_x) walls(x_, fx, box_.xlo, box_.xhi);
    if (!box_.periodic_y) walls(y_, fy, box_.ylo, box_.yhi);
    return u;
  }

  static double max_force(const std::vector<double>& fx, const std::vector<double>& fy) {
    double m = 0;
    for (std::size_t i = 0; i < fx.size(); ++i) m = std::max(m, fx[i] * fx[i] + fy[i] * fy[i]);
    return std::sqrt(m);
  }

  const Box& box_;
  std::vector<double>& x_;
  std::vector<double>& y_;
  const std::vector<double>& r_;
  double rmin_, skin_, rmax_;
  std::vector<double> xref_, yref_;  ///< positions at the last list build
  std::vector<double> vx_, vy_, fx_, fy_;
  std::vector<Pair> pairs_;
};

constexpr std::array<PorosityFit, 3> kFits = {PorosityFit::adjust_ly, PorosityFit::adjust_lx,
                                              PorosityFit::scale_radii};

}  // namespace

std::string_view porosity_fit_name(PorosityFit f) {
  switch (f) {
    case PorosityFit::adjust_ly:
      return "adjust_ly";
    case PorosityFit::adjust_lx:
      return "adjust_lx";
    case PorosityFit::scale_radii:
      return "scale_radii";
  }
  return "unknown";
}

std::optional<PorosityFit> parse_porosity_fit(std::string_view name) {
  for (PorosityFit f : kFits)
    if (porosity_fit_name(f) == name) return f;
  return std::nullopt;
}

std::array<std::string_view, 3> porosity_fit_names() {
  std::array<std::string_view, 3> out;
  for (std::size_t k = 0; k < kFits.size(); ++k) out[k] = porosity_fit_name(kFits[k]);
  return out;
}

Sample make_random_packing(const RandomPackingParams& p, RandomPackingReport* report,
                           const ProgressLine& progress) {
  std::vector<Problem> problems;
  if (!(p.rmin > 0 && std::isfinite(p.rmin)))
    problems.push_back({"rmin", fmt(p.rmin), "must be > 0"});
  if (!(p.rmax >= p.rmin && std::isfinite(p.rmax)))
    problems.push_back({"rmax", fmt(p.rmax), "must be >= rmin"});
  if (!(p.porosity > 0 && p.porosity < 1))
    problems.push_back({"porosity", fmt(p.porosity), "must be in (0, 1)"});
  const bool given_n = p.n_particles > 0;
  const bool lx_free = given_n && p.fit == PorosityFit::adjust_lx;
  const bool ly_free = given_n && p.fit == PorosityFit::adjust_ly;
  if (!lx_free && !(p.lx > 0 && std::isfinite(p.lx)))
    problems.push_back({"lx", fmt(p.lx), "must be > 0"});
  if (!ly_free && !(p.ly > 0 && std::isfinite(p.ly)))
    problems.push_back({"ly", fmt(p.ly), "must be > 0"});
  if (p.n_particles > kMaxParticles)
    problems.push_back({"n_particles", std::to_string(p.n_particles),
                        "more than the " + std::to_string(kMaxParticles) + " particles a sample may have"});
  if (!(p.bond_tolerance_rmin >= 0 && std::isfinite(p.bond_tolerance_rmin)))
    problems.push_back({"bond_tolerance_rmin", fmt(p.bond_tolerance_rmin), "must be finite and >= 0"});
  if (!(p.fire_tolerance > 0))
    problems.push_back({"fire_tolerance", fmt(p.fire_tolerance), "must be > 0"});
  throw_if_any(problems);

  const double solid = 1 - p.porosity;
  std::mt19937_64 gen(p.seed);

  // Steps 1-2: radii and count.
  std::vector<double> r;
  double area = 0;  // running sum for the count only; the fit uses total_disc_area
  if (given_n) {
    r.resize(p.n_particles);
    for (double& v : r) v = p.rmin + (p.rmax - p.rmin) * uniform01(gen);
  } else {
    const double target = solid * p.lx * p.ly;
    if (target / (kPi * p.rmin * p.rmin) > static_cast<double>(kMaxParticles))
      throw InputError(Problem{"box", fmt(p.lx) + " x " + fmt(p.ly) + " m", "needs more than the " +
                       std::to_string(kMaxParticles) + " particles a sample may have"});
    while (true) {
      const double v = p.rmin + (p.rmax - p.rmin) * uniform01(gen);
      const double a = kPi * v * v;
      if (area + a > target) {
        // Keep the last disc only if that brings the area closer to the target.
        if (area + a - target < target - area || r.empty()) {
          r.push_back(v);
          area += a;
        }
        break;
      }
      r.push_back(v);
      area += a;
    }
  }

  // Step 3: exact nominal porosity.
  area = total_disc_area(r);
  Box box;
  box.periodic_x = p.periodic_x;
  box.periodic_y = p.periodic_y;
  box.xhi = p.lx;
  box.yhi = p.ly;
  switch (p.fit) {
    case PorosityFit::adjust_ly:
      box.yhi = area / (solid * p.lx);
      break;
    case PorosityFit::adjust_lx:
      box.xhi = area / (solid * p.ly);
      break;
    case PorosityFit::scale_radii: {
      const double f = std::sqrt(solid * p.lx * p.ly / area);
      for (double& v : r) v *= f;
      break;
    }
  }
  const double rmin = *std::min_element(r.begin(), r.end());
  const double rmax = *std::max_element(r.begin(), r.end());
  const double gap = p.bond_gap();
  {
    const double reach = 2 * rmax + std::max(gap, kSkinRel * rmin);
    auto check_len = [&](bool periodic, double len, const char* axis) {
      if (periodic && !(len > 2 * reach))
        problems.push_back({std::string("box/l") + axis, fmt(len),
                            "a periodic length must exceed 2 (2 rmax + max(bond gap, skin)) = " + fmt(2 * reach)});
      if (!periodic && !(len > 2 * rmax))
        problems.push_back({std::string("box/l") + axis, fmt(len), "a walled length must exceed 2 rmax = " + fmt(2 * rmax)});
    };
    check_len(box.periodic_x, box.lx(), "x");
    check_len(box.periodic_y, box.ly(), "y");
    throw_if_any(problems);
  }

  // Step 4: initial centres.
  const std::size_t n = r.size();
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double ux = uniform01(gen), uy = uniform01(gen);
    x[i] = box.periodic_x ? box.xlo + ux * box.lx() : box.xlo + r[i] + ux * (box.lx() - 2 * r[i]);
    y[i] = box.periodic_y ? box.ylo + uy * box.ly() : box.ylo + r[i] + uy * (box.ly() - 2 * r[i]);
  }
  spatial_sort(box, 2 * rmax, x, y, r);  // locality during the relaxation too

  // Step 5: relax the overlaps.
  OverlapRelaxation relax(box, x, y, r, rmin);
  if (progress) progress("relaxing the overlaps of " + std::to_string(n) + " discs (FIRE)");
  const RandomPackingReport rep = relax.run(p.fire_tolerance, p.max_iterations, progress);
  if (report) *report = rep;

  // Step 6: wrap, check, renumber.
  for (std::size_t i = 0; i < n; ++i) {
    if (box.periodic_x) x[i] = wrap(x[i], box.xlo, box.xhi);
    if (box.periodic_y) y[i] = wrap(y[i], box.ylo, box.yhi);
    if ((!box.periodic_x && !(x[i] >= box.xlo && x[i] <= box.xhi)) ||
        (!box.periodic_y && !(y[i] >= box.ylo && y[i] <= box.yhi)))
      throw NumericalError("random_packing: disc " + std::to_string(i) +
                           " was pushed through a wall; the porosity is too low for this box");
  }
  spatial_sort(box, 2 * rmax, x, y, r);

  Sample s;
  s.box = box;
  s.x = std::move(x);
  s.y = std::move(y);
  s.r = std::move(r);
  std::ostringstream os;
  os.precision(17);
  os << "random_packing seed=" << p.seed << " n=" << n << " rmin=" << p.rmin << " rmax=" << p.rmax
     << " porosity=" << p.porosity << " box=" << box.lx() << "x" << box.ly()
     << " periodic=" << (box.periodic_x ? "x" : "") << (box.periodic_y ? "y" : "")
     << " fit=" << porosity_fit_name(p.fit) << " bond_gap=" << gap
     << " fire_iterations=" << rep.iterations << " fire_residual=" << rep.residual
     << (rep.converged ? "" : " NOT CONVERGED");
  s.origin = os.str();

  // Step 7: bond.
  make_bonds(s, gap);
  return s;
}

}  // namespace ddem
