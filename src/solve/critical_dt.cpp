#include "solve/critical_dt.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "core/error.hpp"
#include "core/random.hpp"
#include "physics/ddem.hpp"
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

// The largest eigenvalue of M^{-1/2} (K_xx + K_xe E) M^{-1/2}, where E maps positions q to
// strains through their stress sums: eps = respond(tau(q, 0)), tau(q, 0) = -K_ex q (from
// linear_forces, whose forces of (q, eps) are -(K_xx q + K_xe eps)), twice per Lanczos step.
//  - equilibrated: the balanced strains, K_xx + K_xe E = K*, the condensed stiffness;
//  - the lagged schemes' period doubling: K_eff (lagged_limit_omega below).
template <class Respond>
double strain_coupled_lambda(const System& s, const Dofs& d, const CriticalStepOptions& o,
                             Respond respond, int& iterations, bool& converged, double& probable) {
  std::vector<double> q(d.inv_sqrt_mass.size()), f, tau, eps(s.strain.size(), 0.0);
  const std::vector<double> none(s.strain.size(), 0.0);
  return largest_eigenvalue(
      d, o,
      [&](const std::vector<double>& v, std::vector<double>& w) {
        for (std::size_t k = 0; k < q.size(); ++k) q[k] = v[k] * d.inv_sqrt_mass[k];
        linear_forces(s, d, q, none, f, tau);
        respond(tau, eps);
        linear_forces(s, d, q, eps, f, tau);
        for (std::size_t k = 0; k < q.size(); ++k) w[k] = -f[k] * d.inv_sqrt_mass[k];
      },
      iterations, converged, probable);
}

// omega*_max of the condensed system M^{-1/2} K* M^{-1/2}; not converged, erring upward as
// DEM's estimate does (dem_critical_step): the probable bound, at most DEM's omega_max (K* <=
// K_xx), which the caller passes.
double condensed_omega(const System& s, const CriticalStepOptions& o, double dem_omega_max) {
  const StrainCondensation cond(s);
  int iterations = 0;
  bool converged = false;
  double probable = 0;
  const double lambda = strain_coupled_lambda(
      s, make_dofs(s), o,
      [&](const std::vector<double>& tau, std::vector<double>& eps) { cond.balanced_strains(tau, eps); },
      iterations, converged, probable);
  if (converged) return std::sqrt(std::max(lambda, 0.0));
  return std::min(std::sqrt(std::max(lambda, probable)), dem_omega_max);
}

// block_jacobi's strain response at lambda = -1 (critical_dt.hpp): eps = beta R P^{-1} R (-tau),
// R = D^{1/2} (strain_scaling_roots), P = (2 - beta) D - beta W in the compliance form, with
// D = I + blockdiag(H^) (block_jacobi's P_s) and W the off-diagonal part of H^. -D < W < D
// (D -+ W are I plus sums of squares over the bonds), so D^{-1} P lies in (2 - 2 beta, 2)
// whatever the coupling (the damping's doing, physics/ddem.hpp), and P^{-1} is replaced by a
// Chebyshev polynomial S of degree k in D^{-1} P times D^{-1} on that interval (Saad, Iterative
// Methods for Sparse Linear Systems, 2nd ed., Algorithm 12.1): S is symmetric and
// (1 - eps) P^{-1} <= S <= (1 + eps) P^{-1} with eps = 1 / T_k((hi + lo) / (hi - lo)), so with
// the response scaled by 1 / (1 - eps) the operator K_xx + beta K^_xe S K^_ex / (1 - eps) is at
// or above K_eff, and its omega_max too. At beta = 0.9, k = 23 for eps = 1e-6. No factor:
// memory and time linear in the discs (one pass over the bonds per degree), where a sparse
// Cholesky factor of P took 6x the memory at 5e4 discs (368 against 63 MB for `ddem run
// --check` of the bench strip) and grows as n log n.
class BlockJacobiResponse {
 public:
  static constexpr double kEps = 1e-6;

  BlockJacobiResponse(const System& s, const Dofs& d) : s_(s), root_(strain_scaling_roots(s)) {
    const std::size_t n = s.n_particles();
    // Per bond end, R_p r_p g for g = g_nn and g_tn (physics/ddem.hpp): H^ is the sum over the
    // bonds of kn a a^T + kt c c^T with a = (its two ends' R r g_nn), c likewise.
    tangential_ = s.kt != 0;
    an_.resize(6 * s.n_bonds());
    if (tangential_) at_.resize(6 * s.n_bonds());
    own_.assign(n, Mat3{});
    for (std::size_t b = 0; b < s.n_bonds(); ++b) {
      const TangentialRest& rest = d.rest(s, b);
      const double nx = rest.n0x, ny = rest.n0y;
      const double gn[3] = {nx * nx, ny * ny, nx * ny};
      const double gt[3] = {-nx * ny, nx * ny, 0.5 * (nx * nx - ny * ny)};
      for (std::size_t end = 0; end < 2; ++end) {
        const auto p = static_cast<std::size_t>(end == 0 ? s.bi[b] : s.bj[b]);
        double* a = &an_[6 * b + 3 * end];
        mat3_times(root_[p], gn, a);
        for (std::size_t k = 0; k < 3; ++k) a[k] *= s.r[p];
        double* c = tangential_ ? &at_[6 * b + 3 * end] : nullptr;
        if (c) {
          mat3_times(root_[p], gt, c);
          for (std::size_t k = 0; k < 3; ++k) c[k] *= s.r[p];
        }
        for (std::size_t u = 0; u < 3; ++u)  // blockdiag(H^)
          for (std::size_t v = 0; v < 3; ++v)
            own_[p][3 * u + v] += s.kn * a[u] * a[v] + (c ? s.kt * c[u] * c[v] : 0.0);
      }
    }
    inv_.resize(n);
    using M3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    for (std::size_t i = 0; i < n; ++i)
      Eigen::Map<M3>(inv_[i].data()) = (Eigen::Matrix3d::Identity() + Eigen::Map<const M3>(own_[i].data())).inverse();
    const double lo = 2 - 2 * kBlockJacobiDamping, hi = 2;
    theta_ = (hi + lo) / 2;
    delta_ = (hi - lo) / 2;
    const double spread = std::acosh(theta_ / delta_);
    degree_ = static_cast<int>(std::ceil(std::acosh(1 / kEps) / spread));
    scale_ = kBlockJacobiDamping / (1 - 1 / std::cosh(degree_ * spread));
    x_.resize(3 * n);
    r_.resize(3 * n);
    p_.resize(3 * n);
    u_.resize(3 * n);
  }

  // eps = beta R S R (-tau) / (1 - eps): the Chebyshev iteration on P x = R (-tau) from x = 0,
  // per degree one pass over the bonds (u = H^ p) and one over the particles.
  void operator()(const std::vector<double>& tau, std::vector<double>& eps) {
    const std::size_t n = s_.n_particles();
    const double beta = kBlockJacobiDamping, sigma = theta_ / delta_;
    double rho = 1 / sigma;
    for (std::size_t i = 0; i < n; ++i) {
      mat3_times(root_[i], &tau[3 * i], &r_[3 * i]);
      for (std::size_t c = 0; c < 3; ++c) r_[3 * i + c] = -r_[3 * i + c];
      mat3_times(inv_[i], &r_[3 * i], &p_[3 * i]);
      for (std::size_t c = 0; c < 3; ++c) p_[3 * i + c] /= theta_;
    }
    std::fill(x_.begin(), x_.end(), 0.0);
    for (int k = 1; k < degree_; ++k) {
      hessian(p_.data(), u_.data());
      const double next = 1 / (2 * sigma - rho);
      const double keep = next * rho, step = 2 * next / delta_;
      rho = next;
      for (std::size_t i = 0; i < n; ++i) {
        double* pi = &p_[3 * i];
        double* ri = &r_[3 * i];
        double own[3], t[3];
        mat3_times(own_[i], pi, own);
        for (std::size_t c = 0; c < 3; ++c) {
          x_[3 * i + c] += pi[c];
          ri[c] -= (2 - beta) * pi[c] - beta * u_[3 * i + c] + 2 * own[c];  // r -= P p
        }
        mat3_times(inv_[i], ri, t);
        for (std::size_t c = 0; c < 3; ++c) pi[c] = keep * pi[c] + step * t[c];
      }
    }
    for (std::size_t m = 0; m < x_.size(); ++m) x_[m] += p_[m];
    eps.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      mat3_times(root_[i], &x_[3 * i], &eps[3 * i]);
      for (std::size_t c = 0; c < 3; ++c) eps[3 * i + c] *= scale_;
    }
  }

 private:
  // w = H^ z over the bonds.
  void hessian(const double* z, double* w) const {
    std::fill(w, w + 3 * s_.n_particles(), 0.0);
    const double kn = s_.kn, kt = s_.kt;
    for (std::size_t b = 0; b < s_.n_bonds(); ++b) {
      const auto i = 3 * static_cast<std::size_t>(s_.bi[b]), j = 3 * static_cast<std::size_t>(s_.bj[b]);
      const double* a = &an_[6 * b];
      const double sn = kn * (a[0] * z[i] + a[1] * z[i + 1] + a[2] * z[i + 2] + a[3] * z[j] + a[4] * z[j + 1] + a[5] * z[j + 2]);
      for (std::size_t c = 0; c < 3; ++c) {
        w[i + c] += sn * a[c];
        w[j + c] += sn * a[3 + c];
      }
      if (!tangential_) continue;
      const double* t = &at_[6 * b];
      const double st = kt * (t[0] * z[i] + t[1] * z[i + 1] + t[2] * z[i + 2] + t[3] * z[j] + t[4] * z[j + 1] + t[5] * z[j + 2]);
      for (std::size_t c = 0; c < 3; ++c) {
        w[i + c] += st * t[c];
        w[j + c] += st * t[3 + c];
      }
    }
  }

  const System& s_;
  std::vector<Mat3> root_;       ///< R_i
  bool tangential_ = false;
  std::vector<double> an_, at_;  ///< per bond: its ends' R r g_nn (and R r g_tn), 6 each
  std::vector<Mat3> own_, inv_;  ///< blockdiag(H^) and D^{-1}
  double theta_ = 0, delta_ = 0, scale_ = 1;  ///< scale_: beta / (1 - eps)
  int degree_ = 0;
  std::vector<double> x_, r_, p_, u_;  ///< the Chebyshev iteration's
};

// The lagged schemes' limit (critical_dt.hpp): omega_max of M^{-1/2} K_eff M^{-1/2} by the
// Lanczos iteration, the strains' response through BlockJacobiResponse (block_jacobi, at or
// above K_eff's) or through a sparse Cholesky factor of P = (2 - beta) I - beta H^ (relaxed,
// lagged: their P has no bound on its conditioning, and the factor also tells whether it is
// positive definite; a Chebyshev polynomial needed 200 degrees per step 0.1 % below the lagged
// kn/Ep limit of a 5e4-disc hex cell, 521 s, against 67 s with the factor). Not converged: the
// probable bound. No value (nullopt) where P is not positive definite: the strain update
// diverges with the positions held (an eigenvalue of its iteration at or below -1), at any step.
std::optional<double> lagged_limit_omega(const System& s, const CriticalStepOptions& o,
                                         int& iterations, bool& converged) {
  const Dofs d = make_dofs(s);
  double probable = 0, lambda = 0;
  if (s.strain_scheme == StrainScheme::block_jacobi) {
    BlockJacobiResponse respond(s, d);
    lambda = strain_coupled_lambda(s, d, o, std::ref(respond), iterations, converged, probable);
  } else {
    const double beta = s.strain_scheme == StrainScheme::relaxed ? s.relaxation : 1.0;
    std::optional<StrainCondensation> cond;
    try {
      cond.emplace(s, StrainCondensation::Preconditioner::factor, StrainMatrix{2 - beta, -beta});
    } catch (const NumericalError&) {
      return std::nullopt;
    }
    lambda = strain_coupled_lambda(
        s, d, o,
        [&](const std::vector<double>& tau, std::vector<double>& eps) {
          cond->balanced_strains(tau, eps);
          for (double& e : eps) e *= -beta;
        },
        iterations, converged, probable);
  }
  return std::sqrt(std::max(lambda, converged ? 0.0 : probable));
}

}  // namespace

void linear_forces(const System& s, const std::vector<double>& q, const std::vector<double>& eps,
                   std::vector<double>& f, std::vector<double>& tau) {
  linear_forces(s, make_dofs(s), q, eps, f, tau);
}

CriticalStep critical_time_step(const System& s, const CriticalStepOptions& o) {
  CriticalStep out = dem_critical_step(s, o);
  out.dt_cr_dem = out.dt_cr;
  // Nothing to add where DEM's step is 0 (stiffness over mass beyond double precision: callers
  // refuse dt_cr = 0) or infinite (nothing held by a bond).
  if (!s.has_strain() || !o.coupled || !(out.dt_cr > 0 && std::isfinite(out.dt_cr))) return out;
  if (s.strain_scheme == StrainScheme::equilibrated) {
    if (o.condensed) out.omega_condensed = condensed_omega(s, o, out.omega_max);
    return out;
  }
  // Lagged schemes: the period-doubling limit (critical_dt.hpp), never above DEM's step.
  int iterations = 0;
  bool converged = false;
  const std::optional<double> omega = lagged_limit_omega(s, o, iterations, converged);
  out.iterations += iterations;
  out.converged = out.converged && converged;
  if (!omega) {
    out.stable_step_exists = false;
    return out;
  }
  if (*omega > out.omega_max) {
    out.method = converged ? "lagged_lanczos" : "lagged_lanczos_bound";
    out.dt_cr *= out.omega_max / *omega;
    out.omega_max = *omega;
  }
  return out;
}

}  // namespace ddem
