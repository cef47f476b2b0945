#include "solve/strain_condensation.hpp"


#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"
#include "core/format.hpp"
#include "solve/graph_order.hpp"

namespace ddem {
namespace {
// Evaluations after which balance() refactors K at the current geometry.
constexpr int kRefreshAfter = 20;
using M3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using SpMat = Eigen::SparseMatrix<double>;
Mat3 from_eigen(const M3& m) {
  Mat3 out;
  Eigen::Map<M3>(out.data()) = m;
  return out;
}

// The particle graph, one edge per bonded pair.
CsrGraph particle_graph(const System& s) {
  std::vector<std::vector<idx_t>> adj(s.n_particles());
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const auto i = static_cast<std::size_t>(s.bi[b]), j = static_cast<std::size_t>(s.bj[b]);
    adj[i].push_back(static_cast<idx_t>(j));  // (a bond to its own periodic image: dropped)
    adj[j].push_back(static_cast<idx_t>(i));
  }
  return csr_graph(std::move(adj));
}

// The particle graph as a symmetric pattern matrix (unit diagonal), rows and columns in
// elimination order when `order` is given.
SpMat pattern(const CsrGraph& g, const std::vector<idx_t>* order) {
  const std::size_t n = g.xadj.size() - 1;
  std::vector<idx_t> slot(n);
  for (std::size_t k = 0; k < n; ++k) slot[order ? static_cast<std::size_t>((*order)[k]) : k] = static_cast<idx_t>(k);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(n + g.adjncy.size());
  for (std::size_t v = 0; v < n; ++v) {
    t.emplace_back(slot[v], slot[v], 1.0);
    for (idx_t k = g.xadj[v]; k < g.xadj[v + 1]; ++k)
      t.emplace_back(slot[v], slot[static_cast<std::size_t>(g.adjncy[static_cast<std::size_t>(k)])], 1.0);
  }
  SpMat p(static_cast<int>(n), static_cast<int>(n));
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

// Blocks of the Cholesky factor of the particle graph in the given order (symbolic only).
long factor_blocks(const CsrGraph& g, const std::vector<idx_t>& order) {
  Eigen::SimplicialLLT<SpMat, Eigen::Lower, Eigen::NaturalOrdering<int>> symbolic;
  symbolic.analyzePattern(pattern(g, &order));
  return static_cast<long>(symbolic.matrixL().nestedExpression().nonZeros());
}

// The fill-reducing order of the particle graph: METIS nested dissection or AMD, whichever
// leaves fewer blocks in the factor (nested dissection on large 2D networks, AMD on small ones).
std::vector<idx_t> particle_order(const System& s) {
  const CsrGraph g = particle_graph(s);
  std::vector<idx_t> nd = nested_dissection(g);
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p;
  Eigen::AMDOrdering<int>()(pattern(g, nullptr), p);  // p.indices()[k]: eliminated k-th
  std::vector<idx_t> amd(p.indices().data(), p.indices().data() + p.indices().size());
  return factor_blocks(g, amd) < factor_blocks(g, nd) ? amd : nd;
}

// S_p's square root and the pseudo-inverse of that root (symmetric PSD, by eigen-decomposition;
// nu_p = 0.5 in plane strain leaves one zero eigenvalue, whose root and inverse root are 0).
struct UnitRoots {
  M3 root, pinv;
};
UnitRoots unit_roots(const Mat3& compliance) {
  const Eigen::Matrix3d sp_sym = Eigen::Map<const M3>(compliance.data());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(sp_sym);
  const double top = es.eigenvalues().cwiseAbs().maxCoeff();
  Eigen::Vector3d root_l, pinv_l;
  for (int k = 0; k < 3; ++k) {
    const double l = es.eigenvalues()[k];
    const bool zero = !(l > 1e-12 * top);
    root_l[k] = zero ? 0.0 : std::sqrt(l);
    pinv_l[k] = zero ? 0.0 : 1.0 / std::sqrt(l);
  }
  const Eigen::Matrix3d v = es.eigenvectors();
  return {v * root_l.asDiagonal() * v.transpose(), v * pinv_l.asDiagonal() * v.transpose()};
}
}  // namespace

std::vector<Mat3> strain_scaling_roots(const System& s) {
  const M3 root = unit_roots(s.compliance).root;
  std::vector<Mat3> out(s.n_particles());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = from_eigen(root / std::sqrt(s.particle_area(i)));
  return out;
}

Eigen::SparseMatrix<double> strain_hessian(const System& s, bool current, bool diagonal_only) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve((diagonal_only ? 18 : 36) * s.n_bonds());
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    double nx, ny;
    if (current && !s.small_strain()) {
      double dx, dy;
      s.branch(b, dx, dy);
      const double len = std::sqrt(dx * dx + dy * dy);
      nx = dx / len;
      ny = dy / len;
    } else {
      s.rest_direction(b, nx, ny);
    }
    const double gn[3] = {nx * nx, ny * ny, nx * ny};
    const double gt[3] = {-nx * ny, nx * ny, 0.5 * (nx * nx - ny * ny)};
    const std::size_t p[2] = {static_cast<std::size_t>(s.bi[b]), static_cast<std::size_t>(s.bj[b])};
    for (int a = 0; a < 2; ++a)
      for (int c = 0; c < 2; ++c) {
        if (diagonal_only && a != c) continue;
        const double rr = s.r[p[a]] * s.r[p[c]];
        for (int u = 0; u < 3; ++u)
          for (int v = 0; v < 3; ++v)
            t.emplace_back(static_cast<int>(3 * p[a]) + u, static_cast<int>(3 * p[c]) + v,
                           rr * (s.kn * gn[u] * gn[v] + s.kt * gt[u] * gt[v]));
      }
  }
  const int n = static_cast<int>(3 * s.n_particles());
  Eigen::SparseMatrix<double> h(n, n);
  h.setFromTriplets(t.begin(), t.end());
  return h;
}

StrainCondensation::StrainCondensation(const System& s, Preconditioner kind, StrainMatrix matrix)
    : kind_(kind), matrix_(matrix) {
  if (!s.has_strain()) throw std::logic_error("StrainCondensation: needs a ddem system");
  const std::size_t n = s.n_particles();
  root_ = strain_scaling_roots(s);
  const UnitRoots unit = unit_roots(s.compliance);
  pinv_root_.resize(n);
  for (std::size_t i = 0; i < n; ++i) pinv_root_[i] = from_eigen(unit.pinv * std::sqrt(s.particle_area(i)));
  // Elimination order: particle order[k] takes block slot k (block diagonal: any order).
  slot_.assign(n, 0);
  if (kind_ == Preconditioner::factor) {
    const std::vector<idx_t> order = particle_order(s);
    for (std::size_t k = 0; k < n; ++k) slot_[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
  } else {
    for (std::size_t k = 0; k < n; ++k) slot_[k] = static_cast<std::int32_t>(k);
  }
  factorize(s, false);
  z_.assign(3 * n, 0.0);
  w_.assign(3 * n, 0.0);
  load(s);
  // Round-off floor of r = D^{1/2} tau - z: each bond's h and u_t are differences of
  // coordinates of size `scale`, so they carry an absolute error of a few ulps of it, and tau
  // sums these times (kn + kt) r_i. Residuals below 4 eps times that sum are noise.
  double scale = std::max(s.box.lx(), s.box.ly());
  for (std::size_t i = 0; i < n; ++i) scale = std::max({scale, std::abs(s.x0[i]), std::abs(s.y0[i])});
  std::vector<double> sum(n, 0.0);
  for (std::size_t b = 0; b < s.n_bonds(); ++b)
    for (const std::int32_t p : {s.bi[b], s.bj[b]})
      sum[static_cast<std::size_t>(p)] += (s.kn + s.kt) * s.r[static_cast<std::size_t>(p)] * scale;
  floor_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double row = 0;
    for (int u = 0; u < 3; ++u)
      row = std::max(row, std::abs(root_[i][3 * u]) + std::abs(root_[i][3 * u + 1]) + std::abs(root_[i][3 * u + 2]));
    floor_ = std::max(floor_, 4 * std::numeric_limits<double>::epsilon() * row * sum[i]);
  }
}

void StrainCondensation::factorize(const System& s, bool current) {
  const std::size_t n = n_particles();
  // K = I + R H R with R = blockdiag(D_i^{1/2}) (in general matrix_'s combination of I and
  // R H R), assembled in the permuted order (lower part).
  const int dim = static_cast<int>(3 * n);
  std::vector<Eigen::Triplet<double>> rt;
  rt.reserve(9 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int u = 0; u < 3; ++u)
      for (int w = 0; w < 3; ++w)
        rt.emplace_back(static_cast<int>(3 * i) + u, static_cast<int>(3 * i) + w, root_[i][3 * u + w]);
  SpMat r(dim, dim);
  r.setFromTriplets(rt.begin(), rt.end());
  const SpMat rhr = r * strain_hessian(s, current, kind_ == Preconditioner::block_diagonal) * r;
  std::vector<Eigen::Triplet<double>> lower;
  lower.reserve(static_cast<std::size_t>(rhr.nonZeros()) / 2 + 3 * n);
  const auto at = [this](int k) { return 3 * slot_[static_cast<std::size_t>(k / 3)] + k % 3; };
  for (int c = 0; c < dim; ++c) {
    lower.emplace_back(at(c), at(c), matrix_.identity);
    for (SpMat::InnerIterator it(rhr, c); it; ++it) {
      const int a = at(static_cast<int>(it.row())), b = at(c);
      if (a >= b) lower.emplace_back(a, b, matrix_.hessian * it.value());
    }
  }
  SpMat k(dim, dim);
  k.setFromTriplets(lower.begin(), lower.end());
  Eigen::SimplicialLLT<SpMat, Eigen::Lower, Eigen::NaturalOrdering<int>> factor(k);
  if (factor.info() != Eigen::Success && !matrix_.is_balance())
    throw NumericalError("a DDEM strain matrix is not positive definite");
  if (factor.info() != Eigen::Success)
    throw NumericalError("the strain stiffness K_ee of the particles (positive definite in exact arithmetic) "
                         "failed its Cholesky factorisation: the material's stiffness ratios (kt/kn, kn/Ep, nu_p) "
                         "are beyond double precision");
  // L (scalar, by column) into 3x3 blocks by block column. The symbolic factor of a matrix of
  // dense 3x3 blocks is itself block-structured; entries the scalar pattern lacks stay zero.
  const SpMat& l = factor.matrixL().nestedExpression();
  factor_nonzeros_ = static_cast<long>(l.nonZeros());
  diag_.assign(6 * n, 0.0);
  col_.assign(n + 1, 0);
  row_.clear();
  off_.clear();
  std::vector<std::int64_t> where(n, -1);  // block row -> its block in the current column
  for (std::size_t bc = 0; bc < n; ++bc) {
    const std::int64_t first = static_cast<std::int64_t>(row_.size());
    for (int u = 0; u < 3; ++u) {
      const int c = static_cast<int>(3 * bc) + u;
      for (SpMat::InnerIterator it(l, c); it; ++it) {
        const auto rr = static_cast<std::size_t>(it.row());
        const std::size_t br = rr / 3;
        const int v = static_cast<int>(rr % 3);
        if (br == bc) {
          if (v < u) continue;  // structurally zero (upper part of the diagonal block)
          // row v, column u of the lower triangle: index v (v + 1) / 2 + u
          diag_[6 * bc + static_cast<std::size_t>(v * (v + 1) / 2 + u)] = it.value();
          continue;
        }
        if (where[br] < first) {
          where[br] = static_cast<std::int64_t>(row_.size());
          row_.push_back(static_cast<std::int32_t>(br));
          off_.resize(off_.size() + 9, 0.0);
        }
        off_[static_cast<std::size_t>(9 * where[br] + 3 * v + u)] = it.value();
      }
    }
    col_[bc + 1] = static_cast<std::int64_t>(row_.size());
  }
}

void StrainCondensation::refactor(const System& s) { factorize(s, true); }

void StrainCondensation::solve_in_place(double* w) const {
  const std::size_t n = n_particles();
  const double* d = diag_.data();
  const double* blk = off_.data();
  const std::int32_t* row = row_.data();
  const std::int64_t* col = col_.data();
  // Forward: L y = w, column-oriented (each solved block updates the blocks below it).
  for (std::size_t j = 0; j < n; ++j) {
    double* wj = w + 3 * j;
    const double* dj = d + 6 * j;
    const double y0 = wj[0] / dj[0];
    const double y1 = (wj[1] - dj[1] * y0) / dj[2];
    const double y2 = (wj[2] - dj[3] * y0 - dj[4] * y1) / dj[5];
    wj[0] = y0;
    wj[1] = y1;
    wj[2] = y2;
    for (std::int64_t k = col[j]; k < col[j + 1]; ++k) {
      const double* b = blk + 9 * k;
      double* wi = w + 3 * static_cast<std::size_t>(row[k]);
      wi[0] -= b[0] * y0 + b[1] * y1 + b[2] * y2;
      wi[1] -= b[3] * y0 + b[4] * y1 + b[5] * y2;
      wi[2] -= b[6] * y0 + b[7] * y1 + b[8] * y2;
    }
  }
  // Backward: L^T x = y, row-oriented over the same columns (gathers of solved blocks).
  for (std::size_t j = n; j-- > 0;) {
    double* wj = w + 3 * j;
    double t0 = wj[0], t1 = wj[1], t2 = wj[2];
    for (std::int64_t k = col[j]; k < col[j + 1]; ++k) {
      const double* b = blk + 9 * k;
      const double* xi = w + 3 * static_cast<std::size_t>(row[k]);
      t0 -= b[0] * xi[0] + b[3] * xi[1] + b[6] * xi[2];
      t1 -= b[1] * xi[0] + b[4] * xi[1] + b[7] * xi[2];
      t2 -= b[2] * xi[0] + b[5] * xi[1] + b[8] * xi[2];
    }
    const double* dj = d + 6 * j;
    const double x2 = t2 / dj[5];
    const double x1 = (t1 - dj[4] * x2) / dj[2];
    const double x0 = (t0 - dj[1] * x1 - dj[3] * x2) / dj[0];
    wj[0] = x0;
    wj[1] = x1;
    wj[2] = x2;
  }
}

void StrainCondensation::load(const System& s) {
  for (std::size_t i = 0; i < n_particles(); ++i)
    mat3_times(pinv_root_[i], &s.strain[3 * i], &z_[3 * static_cast<std::size_t>(slot_[i])]);
}

double StrainCondensation::correct(System& s) {
  const std::size_t n = n_particles();
  // z from the current strains each time (9 flops per particle): robust to strains changed
  // outside the stepper, e.g. a perturbation. w = D^{1/2} tau - z, then w <- K^{-1} w.
  double* w = w_.data();
  double* z = z_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t q = 3 * static_cast<std::size_t>(slot_[i]);
    mat3_times(pinv_root_[i], &s.strain[3 * i], z + q);
    double d[3];
    mat3_times(root_[i], &s.tau[3 * i], d);
    for (int k = 0; k < 3; ++k) w[q + static_cast<std::size_t>(k)] = d[k] - z[q + static_cast<std::size_t>(k)];
  }
  solve_in_place(w);
  double change = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t q = 3 * static_cast<std::size_t>(slot_[i]);
    for (int k = 0; k < 3; ++k) z[q + static_cast<std::size_t>(k)] += w[q + static_cast<std::size_t>(k)];
    double e[3];
    mat3_times(root_[i], z + q, e);
    for (int k = 0; k < 3; ++k) {
      change = std::max(change, std::abs(e[k] - s.strain[3 * i + static_cast<std::size_t>(k)]));
      s.strain[3 * i + static_cast<std::size_t>(k)] = e[k];
    }
  }
  return change;
}

double StrainCondensation::imbalance(const System& s, const double* z, double* r) const {
  double worst = 0;
  for (std::size_t i = 0; i < n_particles(); ++i) {
    const std::size_t q = 3 * static_cast<std::size_t>(slot_[i]);
    double d[3];
    mat3_times(root_[i], &s.tau[3 * i], d);
    for (std::size_t k = 0; k < 3; ++k) {
      r[q + k] = d[k] - z[q + k];
      worst = std::max(worst, std::abs(r[q + k]));
    }
  }
  return worst;
}

void StrainCondensation::store(System& s, const double* z) const {
  for (std::size_t i = 0; i < n_particles(); ++i)
    mat3_times(root_[i], z + 3 * static_cast<std::size_t>(slot_[i]), &s.strain[3 * i]);
}

int StrainCondensation::balance(System& s, const std::function<void()>& evaluate,
                                double tolerance, int max_evaluations) {
  const std::size_t m = 3 * n_particles();
  const auto largest = [m](const std::vector<double>& v) {
    double a = 0;
    for (std::size_t k = 0; k < m; ++k) a = std::max(a, std::abs(v[k]));
    return a;
  };
  const auto dot = [m](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0;
    for (std::size_t k = 0; k < m; ++k) d += a[k] * b[k];
    return d;
  };
  // Conjugate gradients on K(x) z = b(x), whose residual b - K(x) z is r = D^{1/2} tau - z:
  // tau is affine in the strains at fixed positions and minus the strain gradient of the bond
  // energy (physics/ddem.hpp), so K(x) = I + D^{1/2} H(x) D^{1/2} is symmetric positive
  // definite in any configuration, and K p is the change of r between z and a trial z + p.
  // A trial that already meets the tolerance is kept (its forces are computed), so in the
  // linear case a step costs one solve and one evaluation.
  load(s);
  r_.resize(m);
  p_.resize(m);
  q_.resize(m);
  const auto met = [&](double r, double z) { return r <= std::max(tolerance * z, floor_); };
  double rho = 0;
  const auto start = [&] {  // the first direction: the preconditioned residual
    w_ = r_;
    solve_in_place(w_.data());
    p_ = w_;
    rho = dot(r_, w_);
  };
  if (met(imbalance(s, z_.data(), r_.data()), largest(z_))) return 0;
  start();
  int evaluations = 0;
  bool refreshed = false;
  while (evaluations < max_evaluations) {
    if (evaluations >= kRefreshAfter && !refreshed) {
      // The factor of another geometry preconditions K(x) poorly: refactor at this one and
      // restart from the current z (its true residual).
      refreshed = true;
      refactor(s);
      store(s, z_.data());
      evaluate();
      ++evaluations;
      if (met(imbalance(s, z_.data(), r_.data()), largest(z_))) return evaluations;
      start();
      continue;
    }
    for (std::size_t k = 0; k < m; ++k) w_[k] = z_[k] + p_[k];
    store(s, w_.data());
    evaluate();
    ++evaluations;
    if (met(imbalance(s, w_.data(), q_.data()), largest(w_))) {
      z_.swap(w_);
      return evaluations;
    }
    for (std::size_t k = 0; k < m; ++k) q_[k] = r_[k] - q_[k];  // K p
    const double pq = dot(p_, q_);
    if (!(pq > 0)) break;  // K is positive definite: only non-finite values come here
    const double alpha = rho / pq;
    for (std::size_t k = 0; k < m; ++k) {
      z_[k] += alpha * p_[k];
      r_[k] -= alpha * q_[k];
    }
    if (met(largest(r_), largest(z_))) {
      store(s, z_.data());
      evaluate();
      return evaluations + 1;
    }
    w_ = r_;
    solve_in_place(w_.data());
    const double rho_next = dot(r_, w_);
    const double beta = rho_next / rho;
    rho = rho_next;
    for (std::size_t k = 0; k < m; ++k) p_[k] = w_[k] + beta * p_[k];
  }
  store(s, z_.data());
  throw NumericalError("step " + std::to_string(s.step) + " (t = " + format_number(s.time) +
                       " s): the strain balance did not reach the relative residual " +
                       format_number(tolerance) + " in " + std::to_string(evaluations) +
                       " evaluations (residual " + format_number(largest(r_) / largest(z_)) + ")");
}

double StrainCondensation::residual(const System& s) {
  load(s);
  r_.resize(z_.size());
  const double worst = imbalance(s, z_.data(), r_.data());
  double size = 0;
  for (const double z : z_) size = std::max(size, std::abs(z));
  return size > 0 ? worst / size : 0.0;
}

void StrainCondensation::balanced_strains(const std::vector<double>& tau0,
                                          std::vector<double>& eps) const {
  const std::size_t n = n_particles();
  std::vector<double> b(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    mat3_times(root_[i], &tau0[3 * i], &b[3 * static_cast<std::size_t>(slot_[i])]);
  solve_in_place(b.data());
  eps.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    mat3_times(root_[i], &b[3 * static_cast<std::size_t>(slot_[i])], &eps[3 * i]);
}

long StrainCondensation::factor_nonzeros() const { return factor_nonzeros_; }

std::size_t StrainCondensation::bytes() const {
  const auto b = [](const auto& v) { return v.size() * sizeof(v[0]); };
  return b(root_) + b(pinv_root_) + b(slot_) + b(diag_) + b(col_) + b(row_) + b(off_) + b(z_) +
         b(w_) + b(r_) + b(p_) + b(q_);
}

}  // namespace ddem
