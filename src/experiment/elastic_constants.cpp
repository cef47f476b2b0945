#include "experiment/elastic_constants.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "solve/system.hpp"

namespace ddem {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The three unit strains in Voigt order: xx, yy and engineering shear gamma = 1 (symmetric G).
CellGradient unit_strain(int k) {
  CellGradient g;
  if (k == 0) g.xx = 1;
  if (k == 1) g.yy = 1;
  if (k == 2) g.xy = g.yx = 0.5;
  return g;
}

// Voigt matrix from its three columns (stress of the unit strains), symmetrised.
ElasticModuli from_columns(const Stress2 col[3]) {
  const double c11 = col[0].xx, c22 = col[1].yy, c66 = col[2].xy;
  const double c12 = 0.5 * (col[0].yy + col[1].xx);
  const double c16 = 0.5 * (col[0].xy + col[2].xx);
  const double c26 = 0.5 * (col[1].xy + col[2].yy);
  return moduli_from_voigt(c11, c22, c12, c66, c16, c26);
}

// DDEM kinematic estimate (see the header): affine centres, no rotation, one uniform particle
// strain e chosen to minimise the energy. With P_b = kn pn pn^T + kt pt pt^T (pn: e -> n.e.n,
// pt: e -> t.e.n), l = r0 and rho = r_i + r_j, a bond's stretch and slip are pn.(l E - rho e)
// and pt.(l E - rho e), so U = E.K_EE.E / 2 + E.K_Ee.e + e.K_ee.e / 2 with K_EE = sum l^2 P_b,
// K_Ee = -sum l rho P_b, K_ee = sum rho^2 P_b. The particle law, in compliance form (no C_p,
// so plane-strain nu_p = 0.5 is fine): A_tot e = -S_p (K_eE E + K_ee e), A_tot = sum A_i,
// i.e. e = T E with T = -(A_tot I + S_p K_ee)^-1 S_p K_eE (S_p K_ee has eigenvalues >= 0, so the
// matrix is invertible), and the stress dU/dE / A = (K_EE + K_Ee T) E / A.
ElasticModuli kinematic_estimate_ddem(const System& sys) {
  using M3 = Eigen::Matrix3d;
  M3 kee_e = M3::Zero(), ke_big = M3::Zero(), kee = M3::Zero();
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    double lx, ly;
    sys.reference_branch(b, lx, ly);
    const double len = std::hypot(lx, ly), nx = lx / len, ny = ly / len;
    const double rho =
        sys.r[static_cast<std::size_t>(sys.bi[b])] + sys.r[static_cast<std::size_t>(sys.bj[b])];
    const Eigen::Vector3d pn(nx * nx, ny * ny, nx * ny);
    const Eigen::Vector3d pt(-nx * ny, nx * ny, 0.5 * (nx * nx - ny * ny));
    const M3 p = sys.kn * pn * pn.transpose() + sys.kt * pt * pt.transpose();
    ke_big += len * len * p;
    kee_e -= len * rho * p;
    kee += rho * rho * p;
  }
  double a_tot = 0;
  for (std::size_t i = 0; i < sys.n_particles(); ++i) a_tot += sys.particle_area(i);
  M3 sp;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) sp(r, c) = sys.compliance[static_cast<std::size_t>(3 * r + c)];
  const M3 t = -(a_tot * M3::Identity() + sp * kee).partialPivLu().solve(sp * kee_e.transpose());
  const M3 c = (ke_big + kee_e * t) / (sys.box.area() * sys.thickness);
  Stress2 col[3];
  for (int k = 0; k < 3; ++k) col[k] = Stress2{c(0, k), c(1, k), c(2, k)};
  return from_columns(col);
}

}  // namespace

PlaneReadings plane_readings(double e2d, double nu2d) {
  PlaneReadings r;
  r.plane_stress = {e2d, nu2d};
  // Plane strain: E2 = E / (1 - nu^2), nu2 = nu / (1 - nu)  =>  nu = nu2 / (1 + nu2).
  const double nu = nu2d / (1 + nu2d);
  r.plane_strain = {e2d * (1 - nu * nu), nu};
  return r;
}

ElasticModuli moduli_from_voigt(double c11, double c22, double c12, double c66, double c16,
                                double c26) {
  ElasticModuli m;
  m.c11 = c11;
  m.c22 = c22;
  m.c12 = c12;
  m.c66 = c66;
  m.c16 = c16;
  m.c26 = c26;
  m.bulk = (c11 + c22 + 2 * c12) / 4;
  m.shear = (c11 + c22 - 2 * c12 + 4 * c66) / 8;
  // Mandel matrices (xx, yy, sqrt2 xy): their Frobenius norm is the tensor norm.
  const double r2 = std::sqrt(2.0);
  const double c[3][3] = {{c11, c12, r2 * c16}, {c12, c22, r2 * c26}, {r2 * c16, r2 * c26, 2 * c66}};
  const double k = m.bulk, mu = m.shear;
  const double iso[3][3] = {{k + mu, k - mu, 0}, {k - mu, k + mu, 0}, {0, 0, 2 * mu}};
  double num = 0, den = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      num += (c[a][b] - iso[a][b]) * (c[a][b] - iso[a][b]);
      den += c[a][b] * c[a][b];
    }
  m.anisotropy = den > 0 ? std::sqrt(num / den) : 0.0;
  m.isotropic = isotropic_readings(k, mu);
  return m;
}

PlaneReadings isotropic_readings(double k, double mu) {
  // The 2D (plane-stress) pair; plane_readings maps it to plane strain, which gives
  // E = mu (3K - mu) / K, nu = (K - mu) / (2K).
  return plane_readings(4 * k * mu / (k + mu), (k - mu) / (k + mu));
}

PlaneReadings uniaxial_stress_moduli(const ElasticModuli& c, int axis) {
  if (axis == 1) return plane_readings(c.c22 - c.c12 * c.c12 / c.c11, c.c12 / c.c11);
  return plane_readings(c.c11 - c.c12 * c.c12 / c.c22, c.c12 / c.c22);
}

ElasticModuli kinematic_estimate(const Sample& sample, const Material& material) {
  throw_if_any(material_problems(material, false));
  return kinematic_estimate(System(sample, material));
}

ElasticModuli kinematic_estimate(const System& sys) {
  if (sys.has_strain()) return kinematic_estimate_ddem(sys);
  // Affine translations, no rotation: q = (0, 0, 0, (G l)_x, (G l)_y, 0) in linear_bond's dofs
  // (its g_n, g_t see only the relative translation G l and the rotations).
  const double kn = sys.kn, kt = sys.kt;  // times thickness
  Stress2 col[3];
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    double lx, ly;
    sys.reference_branch(b, lx, ly);
    const double len = std::hypot(lx, ly);
    const LinearBond g = linear_bond(TangentialRest{lx / len, ly / len, 0.0, 0.0});
    for (int k = 0; k < 3; ++k) {
      const CellGradient e = unit_strain(k);
      const double q3 = e.xx * lx + e.xy * ly, q4 = e.yx * lx + e.yy * ly;
      const double un = g.gn[3] * q3 + g.gn[4] * q4, ut = g.gt[3] * q3 + g.gt[4] * q4;
      // force on i: -(kn un g_n + kt ut g_t) on dofs 0, 1
      const double fx = -(kn * un * g.gn[0] + kt * ut * g.gt[0]);
      const double fy = -(kn * un * g.gn[1] + kt * ut * g.gt[1]);
      col[k].xx += lx * fx;
      col[k].yy += ly * fy;
      col[k].xy += 0.5 * (lx * fy + ly * fx);
    }
  }
  const double scale = 1.0 / (sys.box.area() * sys.thickness);
  for (auto& c : col) {
    c.xx *= scale;
    c.yy *= scale;
    c.xy *= scale;
  }
  return from_columns(col);
}

ElasticConstants elastic_constants(const Sample& sample, const Material& material,
                                   const ElasticConstantsOptions& options) {
  const auto t0 = Clock::now();
  if (!(sample.box.periodic_x && sample.box.periodic_y))
    throw InputError(Problem{"sample", "", "must be periodic in x and y (static periodic homogenisation); for a strip use strip_moduli"});
  throw_if_any(material_problems(material, false));
  ElasticConstants out;
  const System sys(sample, material);  // one build for the solve and the kinematic estimate
  const StaticSolver solver(sys, StaticBoundary{}, options.solver);
  const auto t1 = Clock::now();
  const std::vector<StaticSolution> sol =
      solver.solve({StaticLoad{unit_strain(0), {}, {}, {}}, StaticLoad{unit_strain(1), {}, {}, {}},
                    StaticLoad{unit_strain(2), {}, {}, {}}});
  out.solve_seconds = seconds_since(t1);
  const Stress2 col[3] = {sol[0].stress, sol[1].stress, sol[2].stress};
  out.homogenised = from_columns(col);
  out.kinematic = kinematic_estimate(sys);

  const SampleStats st = compute_stats(sample);
  out.porosity = st.porosity;
  out.bulk_density = st.bulk_density(material.rho_p);
  out.mean_coordination = st.mean_coordination;
  out.n_particles = st.n_particles;
  out.n_bonds = st.n_bonds;
  out.modes = solver.modes();
  out.mean_coordination_active =
      out.modes.active_particles
          ? 2.0 * static_cast<double>(out.modes.active_bonds) /
                static_cast<double>(out.modes.active_particles)
          : 0.0;
  out.n_dofs = solver.n_dofs();
  out.strain_rank = solver.strain_rank();
  out.factor_nonzeros = solver.n_nonzeros_factor();
  out.assembly_seconds = solver.assembly_seconds();
  out.factorisation_seconds = solver.factorisation_seconds();
  out.ordering_seconds = solver.ordering_seconds();
  out.wall_seconds = seconds_since(t0);
  return out;
}

namespace {
std::vector<Problem> strip_problems(const Box& box, std::size_t n) {
  std::vector<Problem> problems;
  if (box.periodic_x) problems.push_back({"sample", "", "must be walled in x (strip moduli)"});
  if (!box.periodic_y) problems.push_back({"sample", "", "must be periodic in y (strip moduli)"});
  if (n == 0) problems.push_back({"sample", "", "has no particles"});
  return problems;
}
}  // namespace

StripModuli strip_moduli(const Sample& sample, const Material& material,
                         const StripOptions& options) {
  std::vector<Problem> problems = strip_problems(sample.box, sample.size());
  for (Problem& p : material_problems(material, false)) problems.push_back(std::move(p));
  throw_if_any(problems);
  return strip_moduli(System(sample, material), options);
}

StripModuli strip_moduli(const System& sys, const StripOptions& options) {
  const auto t0 = Clock::now();
  throw_if_any(strip_problems(sys.box, sys.n_particles()));

  StripModuli out;
  double width = options.layer_width;
  if (!(width > 0)) width = 1.5 * *std::max_element(sys.r.begin(), sys.r.end());
  const double xmin = *std::min_element(sys.x0.begin(), sys.x0.end());
  const double xmax = *std::max_element(sys.x0.begin(), sys.x0.end());
  for (std::size_t p = 0; p < sys.n_particles(); ++p) {
    const bool left = sys.x0[p] < xmin + width, right = sys.x0[p] > xmax - width;
    if (left && right) {
      throw InputError(Problem{"layer_width", format_number(width) + " m", "the end layers overlap (strip too short)"});
    }
    if (left) out.left.push_back(static_cast<std::int32_t>(p));
    if (right) out.right.push_back(static_cast<std::int32_t>(p));
  }
  StaticBoundary boundary;
  boundary.prescribed = out.left;
  boundary.prescribed.insert(boundary.prescribed.end(), out.right.begin(), out.right.end());
  boundary.prescribe_rotation = options.prescribe_rotation;
  const StaticSolver solver(sys, boundary, options.solver);

  // Unit loads: affine values on the layers (StaticLoad with empty values).
  CellGradient xx, shear, yy;
  xx.xx = 1;
  shear.yx = 1;  // simple shear u = (0, gamma x): the images in y are not shifted
  yy.yy = 1;     // the images in y shift by (0, Ly)
  const auto sol = solver.solve({StaticLoad{xx, {}, {}, {}}, StaticLoad{shear, {}, {}, {}},
                                 StaticLoad{yy, {}, {}, {}}});
  const std::size_t nl = out.left.size();
  // Traction on the right face, from both layers' reactions: sigma e_x = (R_right - R_left) / 2.
  auto traction = [&](const StaticSolution& s, double& tx, double& ty) {
    double lxs = 0, lys = 0, rxs = 0, rys = 0;
    for (std::size_t k = 0; k < s.rx.size(); ++k) {
      (k < nl ? lxs : rxs) += s.rx[k];
      (k < nl ? lys : rys) += s.ry[k];
    }
    const double scale = 1.0 / (sys.box.ly() * sys.thickness);
    tx = 0.5 * (rxs - lxs) * scale;
    ty = 0.5 * (rys - lys) * scale;
  };
  double tx, ty;
  traction(sol[0], tx, ty);
  out.c11 = tx;
  traction(sol[1], tx, ty);
  out.c66 = ty;
  traction(sol[2], tx, ty);
  out.c12 = tx;
  out.ux_c11 = sol[0].ux;
  out.uy_c66 = sol[1].uy;
  const double k = out.c11 - out.c66, mu = out.c66;
  out.isotropic = isotropic_readings(k, mu);
  out.modes = solver.modes();
  out.wall_seconds = seconds_since(t0);
  return out;
}

}  // namespace ddem
