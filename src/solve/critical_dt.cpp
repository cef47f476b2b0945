#include "solve/critical_dt.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "core/format.hpp"
#include "core/random.hpp"
#include "solve/stepper.hpp"
#include "solve/strain_condensation.hpp"

namespace ddem {
namespace {

// Degrees of freedom: (ux, uy[, theta]) per particle, scaled by M^{-1/2}; and the bonds' rest
// directions, which the operator reads at every application (computed once here where the
// System keeps none: finite kinematics at kt = 0; from their square roots at every application
// they took a quarter of a 1671-iteration Lanczos run on 5e4 discs).
struct Dofs {
  int per_particle;
  std::vector<double> inv_sqrt_mass;  // per dof; 0 for fixed particles
  std::vector<TangentialRest> own_rest;  // empty where the System's serve
  const TangentialRest& rest(const System& s, std::size_t b) const {
    return own_rest.empty() ? s.rest[b] : own_rest[b];
  }
};

Dofs make_dofs(const System& s) {
  Dofs d;
  d.per_particle = s.has_rotation() ? 3 : 2;
  const std::size_t n = s.n_particles();
  d.inv_sqrt_mass.resize(n * static_cast<std::size_t>(d.per_particle));
  for (std::size_t i = 0; i < n; ++i) {
    const double im = std::sqrt(s.inv_mass[i]);
    d.inv_sqrt_mass[i * d.per_particle] = im;
    d.inv_sqrt_mass[i * d.per_particle + 1] = im;
    if (d.per_particle == 3) d.inv_sqrt_mass[i * 3 + 2] = std::sqrt(s.inv_inertia[i]);
  }
  if (!s.has_rotation()) {  // arms 0: no rotation dofs (also where small strain keeps System::rest)
    d.own_rest.resize(s.n_bonds());
    for (std::size_t b = 0; b < s.n_bonds(); ++b) {
      double nx, ny;
      s.rest_direction(b, nx, ny);
      d.own_rest[b] = TangentialRest{nx, ny, 0.0, 0.0};
    }
  }
  return d;
}

// Indices of the 6 dofs of bond b; -1 for a dof that does not exist (no rotation).
void bond_dofs(const System& s, std::size_t b, int per, long idx[6]) {
  const long i = s.bi[b], j = s.bj[b];
  idx[0] = i * per;
  idx[1] = i * per + 1;
  idx[2] = per == 3 ? i * per + 2 : -1;
  idx[3] = j * per;
  idx[4] = j * per + 1;
  idx[5] = per == 3 ? j * per + 2 : -1;
}

// w = M^{-1/2} K M^{-1/2} v
void apply(const System& s, const Dofs& d, const std::vector<double>& v, std::vector<double>& w) {
  std::fill(w.begin(), w.end(), 0.0);
  if (d.per_particle == 2) {
    // Translations only (kt = 0): the loop below without its zero terms (the same bits, as
    // x + 0 = x), a third of its time.
    const double* __restrict m = d.inv_sqrt_mass.data();
    const double* __restrict vv = v.data();
    double* __restrict ww = w.data();
    for (std::size_t b = 0; b < s.n_bonds(); ++b) {
      const TangentialRest& r = d.own_rest[b];
      const auto i = 2 * static_cast<std::size_t>(s.bi[b]), j = 2 * static_cast<std::size_t>(s.bj[b]);
      const double qix = vv[i] * m[i], qiy = vv[i + 1] * m[i + 1];
      const double qjx = vv[j] * m[j], qjy = vv[j + 1] * m[j + 1];
      const double un = -r.n0x * qix + -r.n0y * qiy + r.n0x * qjx + r.n0y * qjy;
      ww[i] += s.kn * -r.n0x * un * m[i];
      ww[i + 1] += s.kn * -r.n0y * un * m[i + 1];
      ww[j] += s.kn * r.n0x * un * m[j];
      ww[j + 1] += s.kn * r.n0y * un * m[j + 1];
    }
    return;
  }
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const LinearBond lb = linear_bond(d.rest(s, b));
    long idx[6];
    bond_dofs(s, b, d.per_particle, idx);
    double q[6];
    double un = 0, ut = 0;
    for (int k = 0; k < 6; ++k) {
      q[k] = idx[k] < 0 ? 0.0 : v[static_cast<std::size_t>(idx[k])] *
                                    d.inv_sqrt_mass[static_cast<std::size_t>(idx[k])];
      un += lb.gn[k] * q[k];
      ut += lb.gt[k] * q[k];
    }
    for (int k = 0; k < 6; ++k) {
      if (idx[k] < 0) continue;
      const auto r = static_cast<std::size_t>(idx[k]);
      w[r] += (s.kn * lb.gn[k] * un + s.kt * lb.gt[k] * ut) * d.inv_sqrt_mass[r];
    }
  }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += a[k] * b[k];
  return sum;
}

// A portable, seeded start vector in [-1/2, 1/2).
double unit_random(std::uint64_t& state) { return unit_interval(splitmix64(state)) - 0.5; }

// Where the residual criterion does not converge within the iterations allowed (the clustered
// top of a large perfect lattice: periodic hex cells at kt/kn 0.5 needed 204, 582 and 1321
// iterations at 100, 300 and 1000 discs a side, so a few thousand a side exceed the 3000
// allowed), an upper estimate that needs no gap. Kuczynski & Wozniakowski (SIAM J. Matrix
// Anal. Appl. 13, 1992, Theorem 4.2): for a start uniform on the unit sphere of R^N and a
// symmetric positive semidefinite A, the largest Ritz value after k steps is below
// (1 - eps) lambda_max with probability at most 1.648 sqrt(N) exp(-sqrt(eps) (2k - 1)),
// whatever the spectrum. So theta / (1 - eps_k), with eps_k where that equals kLanczosFailure,
// is above lambda_max with probability >= 1 - kLanczosFailure, and at most eps_k above it: at
// N = 2.7e7 dofs after 3000 steps eps_k = 1.5e-5, where Gershgorin's bound is 37 % above
// omega_max on such a lattice. (The start has independent uniform components rather than normal ones; its
// projection on a fixed unit vector has the spherical start's small-ball probability to a
// factor of order 1, which a failure probability of 1e-6 leaves far below any concern.)
constexpr double kLanczosFailure = 1e-6;
double probable_bound(double theta, int steps, double free_dofs) {
  const double root = std::log(1.648 * std::sqrt(free_dofs) / kLanczosFailure) / (2.0 * steps - 1);
  const double eps = root * root;
  return eps < 1 ? theta / (1 - eps) : std::numeric_limits<double>::infinity();
}

}  // namespace

double omega_max_squared_bound(const System& s) {
  const Dofs d = make_dofs(s);
  std::vector<double> row(d.inv_sqrt_mass.size(), 0.0);
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const LinearBond lb = linear_bond(d.rest(s, b));
    long idx[6];
    bond_dofs(s, b, d.per_particle, idx);
    for (int r = 0; r < 6; ++r) {
      if (idx[r] < 0) continue;
      const auto ir = static_cast<std::size_t>(idx[r]);
      for (int c = 0; c < 6; ++c) {
        if (idx[c] < 0) continue;
        const auto ic = static_cast<std::size_t>(idx[c]);
        const double k = s.kn * lb.gn[r] * lb.gn[c] + s.kt * lb.gt[r] * lb.gt[c];
        row[ir] += std::abs(k) * d.inv_sqrt_mass[ir] * d.inv_sqrt_mass[ic];
      }
    }
  }
  double bound = 0;
  for (double v : row) bound = std::max(bound, v);
  return bound;
}

// The largest Ritz value theta of the Lanczos tridiagonal T_k (diagonal alpha, off-diagonal
// beta, next off-diagonal b) and the residual norm |A x - theta x| of its Ritz vector x = V y:
// sqrt(|T y - theta y|^2 + (b y_k)^2), as A V = V T + b v_{k+1} e_k^T. In O(k^2): eigenvalues
// only, then y by inverse iteration on sigma I - T with sigma just above theta, which is
// positive definite, so that elimination needs no pivoting. The full eigenvector matrix
// (O(k^3)) took 5.6 of the 9.1 s of a 10-step `ddem run studies/bench/scene-5e4-kt0.json`
// (1671 iterations on the tiled strip, whose top modes come in near-degenerate clusters).
RitzPair top_ritz_pair(const std::vector<double>& alpha, const std::vector<double>& beta, double b) {
  const std::size_t m = alpha.size();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  es.computeFromTridiagonal(Eigen::Map<const Eigen::VectorXd>(alpha.data(), static_cast<Eigen::Index>(m)),
                            Eigen::Map<const Eigen::VectorXd>(beta.data(), static_cast<Eigen::Index>(m - 1)),
                            Eigen::EigenvaluesOnly);
  RitzPair out;
  out.theta = es.eigenvalues()(static_cast<Eigen::Index>(m) - 1);
  double scale = 0;  // |T| (row sums)
  for (std::size_t k = 0; k < m; ++k)
    scale = std::max(scale, std::abs(alpha[k]) + (k > 0 ? beta[k - 1] : 0.0) + (k + 1 < m ? beta[k] : 0.0));
  if (!(scale > 0)) {  // T = 0 (one step, v in the null space): y = e_1
    out.residual = b;
    return out;
  }
  // sigma - theta = 1e-10 |T|, far above theta's round-off: each iteration damps the other
  // components by 1e-10 |T| / gap (a cluster narrower than that stays mixed, and its width
  // then shows in |T y - theta y|, so the residual stays an honest one).
  const double sigma = out.theta + 1e-10 * scale;
  std::vector<double> y(m, 0.0), c(m), z(m);
  y[0] = 1;  // an unreduced T's eigenvectors all have y_1 != 0
  for (int sweep = 0; sweep < 4; ++sweep) {
    // Thomas elimination on (sigma I - T) z = y: diagonal sigma - alpha, off-diagonal -beta.
    double pivot = sigma - alpha[0];
    c[0] = -(m > 1 ? beta[0] : 0.0) / pivot;
    z[0] = y[0] / pivot;
    for (std::size_t k = 1; k < m; ++k) {
      pivot = sigma - alpha[k] + beta[k - 1] * c[k - 1];
      c[k] = k + 1 < m ? -beta[k] / pivot : 0.0;
      z[k] = (y[k] + beta[k - 1] * z[k - 1]) / pivot;
    }
    for (std::size_t k = m - 1; k-- > 0;) z[k] -= c[k] * z[k + 1];
    double norm = 0;
    for (double e : z) norm += e * e;
    norm = std::sqrt(norm);
    for (std::size_t k = 0; k < m; ++k) y[k] = z[k] / norm;
  }
  double r2 = 0;  // |T y - theta y|^2
  for (std::size_t k = 0; k < m; ++k) {
    double t = (alpha[k] - out.theta) * y[k];
    if (k > 0) t += beta[k - 1] * y[k - 1];
    if (k + 1 < m) t += beta[k] * y[k + 1];
    r2 += t * t;
  }
  out.residual = std::sqrt(r2 + b * b * y[m - 1] * y[m - 1]);
  return out;
}

namespace {

// Largest eigenvalue of a symmetric PSD operator on the dofs (v already M^{-1/2} scaled), by
// the Lanczos iteration from a seeded start: the largest Ritz value theta of the tridiagonal T_k
// rises to lambda_max from below, far faster than a power iteration's Rayleigh quotient (the
// 1e6-disc tiled cell at kt/kn 0.5: 2.7 s against 13.6 s, `ddem bench`). Returned:
// theta + |A x - theta x| for the Ritz vector x (top_ritz_pair): an eigenvalue lies within that
// residual of theta, and the estimate errs upward (a smaller, safe dt_cr). Converged when the
// residual is below tolerance x theta. No reorthogonalisation: in floating point the Ritz values
// stay within the spectrum up to O(eps |A|) (Paige), so the largest one cannot overshoot; lost
// orthogonality only adds copies of converged values.
// Not converged: `probable` is probable_bound at the last check (+inf if none).
template <class Apply>
double largest_eigenvalue(const Dofs& d, const CriticalStepOptions& o, Apply apply_op,
                          int& iterations, bool& converged, double& probable) {
  const std::size_t n = d.inv_sqrt_mass.size();
  std::vector<double> v(n), prev(n, 0.0), w(n);
  std::uint64_t state = o.seed;
  double free = 0;  // the dofs the operator acts on (fixed ones are zero)
  for (std::size_t k = 0; k < n; ++k) {
    v[k] = d.inv_sqrt_mass[k] > 0 ? unit_random(state) : 0;
    free += d.inv_sqrt_mass[k] > 0;
  }
  double norm = std::sqrt(dot(v, v));
  iterations = 0;
  converged = false;
  probable = std::numeric_limits<double>::infinity();
  if (!(norm > 0)) return 0;
  for (double& e : v) e /= norm;
  std::vector<double> alpha, beta;  // T_k: diagonal alpha, off-diagonal beta
  double lambda = 0;
  int next_check = 8;
  for (int it = 1; it <= o.max_iterations; ++it) {
    apply_op(v, w);
    const double a = dot(v, w);
    const double b_prev = beta.empty() ? 0.0 : beta.back();
    for (std::size_t k = 0; k < n; ++k) w[k] -= a * v[k] + b_prev * prev[k];
    alpha.push_back(a);
    const double b = std::sqrt(dot(w, w));
    iterations = it;
    const bool exhausted = !(b > 1e-14 * std::abs(a));  // an invariant subspace: T_k is exact
    if (it >= next_check || exhausted || it == o.max_iterations) {
      next_check = it + std::max(8, it / 8);  // O(k^2) per check: little beside the iterations
      const RitzPair top = top_ritz_pair(alpha, beta, exhausted ? 0.0 : b);
      lambda = top.theta + top.residual;
      probable = probable_bound(top.theta, it, free);
      if (o.progress && it >= 256) {
        char line[128];
        std::snprintf(line, sizeof line, "Lanczos iteration %d: relative residual %.2g, converged below %.2g",
                      it, top.residual / top.theta, o.tolerance);
        o.progress(line);
      }
      if (exhausted || top.residual <= o.tolerance * top.theta) {
        converged = true;
        break;
      }
    }
    beta.push_back(b);
    prev.swap(v);
    for (std::size_t k = 0; k < n; ++k) v[k] = w[k] / b;
  }
  return lambda;
}

CriticalStep dem_critical_step(const System& s, const CriticalStepOptions& o) {
  CriticalStep out;
  const double bound = omega_max_squared_bound(s);
  out.omega_bound = std::sqrt(bound);
  const Dofs d = make_dofs(s);
  double lambda = 0, probable = 0;
  if (bound > 0)
    lambda = largest_eigenvalue(
        d, o, [&](const std::vector<double>& v, std::vector<double>& w) { apply(s, d, v, w); },
        out.iterations, out.converged, probable);
  if (out.converged && lambda <= bound * (1 + 1e-12)) {
    out.method = "lanczos";
    out.omega_max = std::sqrt(lambda);
  } else if (probable < bound) {
    out.method = "lanczos_bound";
    out.omega_max = std::sqrt(probable);
  } else {
    out.method = "gershgorin_bound";
    out.omega_max = out.omega_bound;
  }
  out.dt_cr = out.omega_max > 0 ? 2.0 / (out.omega_max * std::sqrt(1 + o.local_damping))
                                : std::numeric_limits<double>::infinity();
  return out;
}

// linear_forces (critical_dt.hpp) with the rest directions of d (Dofs::rest, the same bits as
// System::rest_direction): condensed_omega calls it twice per Lanczos iteration.
void linear_forces(const System& s, const Dofs& d, const std::vector<double>& q,
                   const std::vector<double>& eps, std::vector<double>& f, std::vector<double>& tau) {
  const int per = d.per_particle;
  f.assign(q.size(), 0.0);
  tau.assign(3 * s.n_particles(), 0.0);
  const bool strain = !eps.empty();
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const TangentialRest& rest = d.rest(s, b);
    const LinearBond lb = linear_bond(rest);
    long idx[6];
    bond_dofs(s, b, per, idx);
    double sn = 0, st = 0;
    for (int k = 0; k < 6; ++k) {
      if (idx[k] < 0) continue;
      const double qk = q[static_cast<std::size_t>(idx[k])];
      sn += lb.gn[k] * qk;
      st += lb.gt[k] * qk;
    }
    const double nx = rest.n0x, ny = rest.n0y;
    const double gnn[3] = {nx * nx, ny * ny, nx * ny};
    const double gtn[3] = {-nx * ny, nx * ny, 0.5 * (nx * nx - ny * ny)};
    const std::size_t i = static_cast<std::size_t>(s.bi[b]), j = static_cast<std::size_t>(s.bj[b]);
    if (strain)
      for (int k = 0; k < 3; ++k) {
        sn -= s.r[i] * gnn[k] * eps[3 * i + k] + s.r[j] * gnn[k] * eps[3 * j + k];
        st -= s.r[i] * gtn[k] * eps[3 * i + k] + s.r[j] * gtn[k] * eps[3 * j + k];
      }
    const double fn = s.kn * sn, ft = s.kt * st;
    for (int k = 0; k < 6; ++k)
      if (idx[k] >= 0) f[static_cast<std::size_t>(idx[k])] -= fn * lb.gn[k] + ft * lb.gt[k];
    for (int k = 0; k < 3; ++k) {
      const double t = fn * gnn[k] + ft * gtn[k];
      tau[3 * i + k] += s.r[i] * t;
      tau[3 * j + k] += s.r[j] * t;
    }
  }
}

// omega*_max of the condensed system M^{-1/2} K* M^{-1/2}; not converged, erring upward as
// DEM's estimate does (dem_critical_step): the probable bound, at most DEM's omega_max (K* <=
// K_xx), which the caller passes.
double condensed_omega(const System& s, const CriticalStepOptions& o, double dem_omega_max) {
  const Dofs d = make_dofs(s);
  const StrainCondensation cond(s);
  std::vector<double> q(d.inv_sqrt_mass.size()), f, tau, eps(s.strain.size(), 0.0);
  int iterations = 0;
  bool converged = false;
  double probable = 0;
  const double lambda = largest_eigenvalue(
      d, o,
      [&](const std::vector<double>& v, std::vector<double>& w) {
        for (std::size_t k = 0; k < q.size(); ++k) q[k] = v[k] * d.inv_sqrt_mass[k];
        std::fill(eps.begin(), eps.end(), 0.0);
        linear_forces(s, d, q, eps, f, tau);
        cond.balanced_strains(tau, eps);
        linear_forces(s, d, q, eps, f, tau);
        for (std::size_t k = 0; k < q.size(); ++k) w[k] = -f[k] * d.inv_sqrt_mass[k];
      },
      iterations, converged, probable);
  if (converged) return std::sqrt(std::max(lambda, 0.0));
  return std::min(std::sqrt(std::max(lambda, probable)), dem_omega_max);
}

}  // namespace

void linear_forces(const System& s, const std::vector<double>& q, const std::vector<double>& eps,
                   std::vector<double>& f, std::vector<double>& tau) {
  linear_forces(s, make_dofs(s), q, eps, f, tau);
}

StepMapProbe step_map_probe(const System& system, double dt, int steps, std::uint64_t seed,
                            int threads) {
  System s = system;
  s.kinematics = Kinematics::small_strain;
  if (s.rest.size() != s.n_bonds()) {
    s.rest.resize(s.n_bonds());
    for (std::size_t b = 0; b < s.n_bonds(); ++b) {
      double nx, ny;
      s.rest_direction(b, nx, ny);
      const double ri = s.r[static_cast<std::size_t>(s.bi[b])], rj = s.r[static_cast<std::size_t>(s.bj[b])];
      s.rest[b] = TangentialRest{nx, ny, contact_arm_i(ri, rj, s.r0[b]), contact_arm_j(ri, rj, s.r0[b])};
    }
  }
  s.set_cell(CellGradient{});
  s.step = 0;
  s.time = 0;
  // A seeded random state (the map is linear: the amplitude is arbitrary).
  std::uint64_t state = seed;
  double rmin = INFINITY;
  for (const double r : s.r) rmin = std::min(rmin, r);
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    const bool free = s.inv_mass[i] > 0;
    s.x[i] = s.x0[i] + (free ? 1e-6 * rmin * unit_random(state) : 0.0);
    s.y[i] = s.y0[i] + (free ? 1e-6 * rmin * unit_random(state) : 0.0);
    s.vx[i] = s.vy[i] = 0;
    if (s.has_rotation()) {
      s.theta[i] = free ? 1e-6 * unit_random(state) : 0.0;
      s.omega[i] = 0;
      s.cos_theta[i] = 1;
      s.sin_theta[i] = 0;
    }
  }
  std::fill(s.strain.begin(), s.strain.end(), 0.0);
  StepperOptions options{dt};
  options.threads = threads;
  auto stepper = make_stepper(s, options);
  for (double& e : s.strain) e += 1e-6 * unit_random(state);
  // The state's norm at every step, in four partial sums per term: with one, each addition
  // waited for the last (`perf record` of `ddem run` of the seed strip tiled 20 times as DDEM,
  // block_jacobi, kn/Ep 1, 5 probes: 9.5 % of the samples here, 5.5 % with four).
  const auto sum_of = [](std::size_t n, auto&& term) {
    double part[4] = {0, 0, 0, 0};
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
      for (std::size_t k = 0; k < 4; ++k) part[k] += term(i + k);
    for (; i < n; ++i) part[0] += term(i);
    return (part[0] + part[1]) + (part[2] + part[3]);
  };
  auto norm = [&]() {
    const double *m = s.mass.data(), *vx = s.vx.data(), *vy = s.vy.data();
    const double *om = s.omega.data(), *ii = s.inv_inertia.data(), *e = s.strain.data();
    double v2 = sum_of(s.n_particles(), [&](std::size_t i) { return m[i] * (vx[i] * vx[i] + vy[i] * vy[i]); });
    if (s.has_rotation())
      v2 += sum_of(s.n_particles(), [&](std::size_t i) { return ii[i] > 0 ? om[i] * om[i] / ii[i] : 0.0; });
    const double e2 = sum_of(s.strain.size(), [&](std::size_t k) { return e[k] * e[k]; });
    return std::sqrt(v2) + std::sqrt(e2);
  };
  auto rescale = [&](double c) {
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      s.x[i] = s.x0[i] + c * (s.x[i] - s.x0[i]);
      s.y[i] = s.y0[i] + c * (s.y[i] - s.y0[i]);
      s.vx[i] *= c;
      s.vy[i] *= c;
      if (s.has_rotation()) {
        s.theta[i] *= c;
        s.omega[i] *= c;
        s.torque[i] *= c;
      }
    }
    for (double& e : s.strain) e *= c;
    for (double& t : s.tau) t *= c;
    for (double& f : s.f) f *= c;
  };
  const int window = 200;
  const int windows = std::max(4, steps / window);
  std::vector<double> log_max;
  double log_scale = 0;
  // Growth per step from the window halfway through those run to the last.
  const auto rate = [&] {
    const std::size_t b = log_max.size() - 1, a = b / 2;
    return b > a ? (log_max[b] - log_max[a]) / (static_cast<double>(b - a) * window) : 0.0;
  };
  for (int w = 0; w < windows; ++w) {
    double top = 0;
    for (int k = 0; k < window; ++k) {
      stepper->advance(1);
      top = std::max(top, norm());
    }
    if (!std::isfinite(top)) return {true, INFINITY};
    log_max.push_back(log_scale + std::log(top));
    if (log_max.back() - log_max.front() > std::log(1e6)) return {true, rate()};  // plainly growing
    if (top > 0) {
      rescale(1 / top);
      log_scale += std::log(top);
    }
  }
  return {log_max.back() - log_max[log_max.size() / 2] > std::log(1.05), rate()};
}

bool step_map_unstable(const System& system, double dt, int steps, std::uint64_t seed, int threads) {
  return step_map_probe(system, dt, steps, seed, threads).unstable;
}

SafetySearch search_stable_safety(const std::function<StepMapProbe(double)>& probe) {
  constexpr double kLowest = 1.0 / 64, kHighest = 0.99, kResolution = 1.01;
  // A stable probe runs all its steps; one above the limit stops once it has grown, the sooner
  // the further above it (the 5e4-disc strip below: 1 to 2 s against a stable probe's 17 to
  // 24). So the search starts at the top and brackets the limit with as few stable probes as it
  // can. The next safety probed:
  //  - the root of the line through the growth rates of the two lowest unstable safeties. The
  //    rate grows with the step above the limit as the square root of the excess (where two
  //    eigenvalues meet on the unit circle) or linearly (where one crosses it), concavely, so
  //    the root lies at or below the limit: mostly a stable probe just below it. Where that
  //    root tells nothing new (at or below lo x 1.01), the root of the line through the squared
  //    rates, at or above the limit for rates between the two laws (exact for the square root).
  //    A root above hi / 1.01 is probed there (then done if stable), but not twice in a row;
  //  - without such a root (two rates rising with the step, above lo x 1.01): 1 % below the
  //    lowest unstable safety, then steps that square each time, until a probe is stable, and
  //    the geometric middle of the bracket once one is.
  // On synthetic probes (tests/solve/test_coupled_critical_dt.cpp) with square-root or linear
  // rates this takes at most 2 stable probes for any limit in [0.02, 0.99], where bisection of
  // [1/64, 0.99] takes 4.7 on average and up to 9.
  // Every probe keeps the bracket [lo stable, hi unstable] and the search ends at the 1 %
  // of a bisection (with the stability taken as monotone in the step, as by any bisection),
  // found with fewer stable probes. `ddem run --check` of studies/bench/scene-5e4-kt0.json's
  // strip as DDEM (block_jacobi, kn/Ep 5, nu_p 0.25): 10 probes, 6 of them stable, 113 s,
  // against bisection of [1/64, 0.99]; now 7 probes, 1 stable, 35 s. The seed strip tiled 10
  // times at (kt/kn, kn/Ep, nu_p) (0, 5, 0.3), (0, 5, 0.45), (0.5, 50, 0.3): 3 to 3.4x faster.
  SafetySearch out;
  const StepMapProbe top = probe(kHighest);
  if (!top.unstable) {
    out.safety = kHighest;  // the largest safety probed; the limit may lie between it and 1
  } else {
    double hi = kHighest, lo = 0, ratio = kResolution;
    double hi_rate = top.rate, above = 0, above_rate = 0;  // u1, its rate; u2, its rate
    bool moved = false;  // the last probe was a root above hi / 1.01, moved down to it
    while (lo == 0 ? hi > kLowest : hi / lo > kResolution * (1 + 1e-12)) {
      const double least = (lo > 0 ? lo : kLowest) * kResolution;  // a root at or below it tells nothing new
      double s = 0;
      if (above > 0 && std::isfinite(above_rate) && hi_rate > 0 && above_rate > hi_rate) {
        s = hi - hi_rate * (above - hi) / (above_rate - hi_rate);
        if (!(s > least))
          s = hi - hi_rate * hi_rate * (above - hi) / (above_rate * above_rate - hi_rate * hi_rate);
      }
      // A root above hi / 1.01 is probed there, but not twice in a row (no descent by 1 % steps).
      const bool move = s >= hi / kResolution;
      if (move) s = moved ? 0 : hi / kResolution;
      moved = move && s > 0;
      if (!(s > least)) {
        moved = false;
        if (lo > 0) {
          s = std::sqrt(lo * hi);
        } else {
          s = std::max(hi / ratio, kLowest);
          ratio *= ratio;
        }
      }
      const StepMapProbe p = probe(s);
      if (p.unstable) {
        above = hi;
        above_rate = hi_rate;
        hi = s;
        hi_rate = p.rate;
      } else {
        lo = s;
      }
    }
    if (lo == 0) {
      out.stable_exists = false;  // unstable at every step tried: above the scheme's limit
      lo = kLowest;
    }
    out.safety = lo;
  }
  return out;
}

CriticalStep critical_time_step(const System& s, const CriticalStepOptions& o) {
  CriticalStep out = dem_critical_step(s, o);
  out.dt_cr_dem = out.dt_cr;
  // No step to probe when DEM's own is 0 (stiffness over mass beyond double precision: callers
  // refuse dt_cr = 0) or infinite (nothing held by a bond).
  if (!s.has_strain() || !o.coupled || !(out.dt_cr > 0 && std::isfinite(out.dt_cr))) return out;
  if (s.strain_scheme == StrainScheme::equilibrated) {
    out.omega_condensed = condensed_omega(s, o, out.omega_max);
    return out;
  }
  // Lagged schemes: the largest stable safety of DEM's (undamped) step, bracketed by probes.
  const double dt_dem = 2.0 / out.omega_max;
  auto probe = [&](double safety) {
    ++out.probe_runs;
    if (o.progress)
      o.progress("step-map probe " + std::to_string(out.probe_runs) + " (" +
                 std::to_string(o.probe_steps) + " steps at " + format_number(safety) +
                 " of DEM's step)");
    return step_map_probe(s, safety * dt_dem, o.probe_steps, o.seed, o.threads);
  };
  const SafetySearch found = search_stable_safety(probe);
  out.probe_safety = found.safety;
  out.stable_step_exists = found.stable_exists;
  if (out.probe_safety < 1) {
    out.method = "step_map_probe";
    out.dt_cr *= out.probe_safety;
    out.omega_max /= out.probe_safety;
  }
  return out;
}

}  // namespace ddem
