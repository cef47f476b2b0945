#include "solve/strain_condensation.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace ddem {
namespace {
using M3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
Mat3 from_eigen(const M3& m) {
  Mat3 out;
  Eigen::Map<M3>(out.data()) = m;
  return out;
}
inline void mul(const Mat3& a, const double* x, double* y) {
  y[0] = a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
  y[1] = a[3] * x[0] + a[4] * x[1] + a[5] * x[2];
  y[2] = a[6] * x[0] + a[7] * x[1] + a[8] * x[2];
}
}  // namespace

Eigen::SparseMatrix<double> strain_hessian(const System& s) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(36 * s.n_bonds());
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    double nx, ny;
    s.rest_direction(b, nx, ny);
    const double gn[3] = {nx * nx, ny * ny, nx * ny};
    const double gt[3] = {-nx * ny, nx * ny, 0.5 * (nx * nx - ny * ny)};
    const std::size_t p[2] = {static_cast<std::size_t>(s.bi[b]), static_cast<std::size_t>(s.bj[b])};
    for (int a = 0; a < 2; ++a)
      for (int c = 0; c < 2; ++c) {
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

StrainCondensation::StrainCondensation(const System& s) {
  if (!s.has_strain()) throw std::logic_error("StrainCondensation: needs a ddem system");
  const std::size_t n = s.n_particles();
  root_.resize(n);
  pinv_root_.resize(n);
  const M3 sp = Eigen::Map<const M3>(s.compliance.data());
  // S_p is symmetric PSD; its square root and pseudo-inverse root by eigen-decomposition.
  const Eigen::Matrix3d sp_sym = sp;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(sp_sym);
  const double top = es.eigenvalues().cwiseAbs().maxCoeff();
  Eigen::Vector3d root_l, pinv_l;
  for (int k = 0; k < 3; ++k) {
    const double l = es.eigenvalues()[k];
    const bool zero = !(l > 1e-12 * top);  // nu_p = 0.5, plane strain: one zero eigenvalue
    root_l[k] = zero ? 0.0 : std::sqrt(l);
    pinv_l[k] = zero ? 0.0 : 1.0 / std::sqrt(l);
  }
  const Eigen::Matrix3d v = es.eigenvectors();
  const M3 root = v * root_l.asDiagonal() * v.transpose();
  const M3 pinv = v * pinv_l.asDiagonal() * v.transpose();
  for (std::size_t i = 0; i < n; ++i) {
    const double a = s.particle_area(i);
    root_[i] = from_eigen(root / std::sqrt(a));
    pinv_root_[i] = from_eigen(pinv * std::sqrt(a));
  }
  // K = I + R H R with R = blockdiag(D_i^{1/2}).
  const int dim = static_cast<int>(3 * n);
  std::vector<Eigen::Triplet<double>> rt;
  rt.reserve(9 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int u = 0; u < 3; ++u)
      for (int w = 0; w < 3; ++w)
        rt.emplace_back(static_cast<int>(3 * i) + u, static_cast<int>(3 * i) + w, root_[i][3 * u + w]);
  SpMat r(dim, dim);
  r.setFromTriplets(rt.begin(), rt.end());
  SpMat id(dim, dim);
  id.setIdentity();
  const SpMat k = SpMat(r * strain_hessian(s) * r) + id;
  factor_.compute(k);
  if (factor_.info() != Eigen::Success)
    throw std::runtime_error("StrainCondensation: Cholesky factorisation failed");
  z_ = Eigen::VectorXd::Zero(dim);
  r_ = Eigen::VectorXd::Zero(dim);
  dz_ = Eigen::VectorXd::Zero(dim);
  load(s);
}

void StrainCondensation::load(const System& s) {
  for (std::size_t i = 0; i < n_particles(); ++i) mul(pinv_root_[i], &s.strain[3 * i], &z_[static_cast<long>(3 * i)]);
}

double StrainCondensation::correct(System& s) {
  const std::size_t n = n_particles();
  // z from the current strains each time (9 flops per particle): robust to strains changed
  // outside the stepper, e.g. a perturbation.
  load(s);
  for (std::size_t i = 0; i < n; ++i) {
    double d[3];
    mul(root_[i], &s.tau[3 * i], d);
    for (int k = 0; k < 3; ++k) r_[static_cast<long>(3 * i) + k] = d[k] - z_[static_cast<long>(3 * i) + k];
  }
  dz_ = factor_.solve(r_);
  z_ += dz_;
  double change = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double e[3];
    mul(root_[i], &z_[static_cast<long>(3 * i)], e);
    for (int k = 0; k < 3; ++k) {
      change = std::max(change, std::abs(e[k] - s.strain[3 * i + k]));
      s.strain[3 * i + k] = e[k];
    }
  }
  return change;
}

double StrainCondensation::residual(const System& s) {
  load(s);
  double worst = 0, size = 0;
  for (std::size_t i = 0; i < n_particles(); ++i) {
    double d[3];
    mul(root_[i], &s.tau[3 * i], d);
    for (int k = 0; k < 3; ++k) {
      const double z = z_[static_cast<long>(3 * i) + k];
      worst = std::max(worst, std::abs(d[k] - z));
      size = std::max(size, std::abs(z));
    }
  }
  return size > 0 ? worst / size : 0.0;
}

void StrainCondensation::balanced_strains(const std::vector<double>& tau0,
                                          std::vector<double>& eps) const {
  const std::size_t n = n_particles();
  Eigen::VectorXd b(static_cast<long>(3 * n));
  for (std::size_t i = 0; i < n; ++i) mul(root_[i], &tau0[3 * i], &b[static_cast<long>(3 * i)]);
  const Eigen::VectorXd z = factor_.solve(b);
  eps.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) mul(root_[i], &z[static_cast<long>(3 * i)], &eps[3 * i]);
}

long StrainCondensation::factor_nonzeros() const {
  return static_cast<long>(factor_.matrixL().nestedExpression().nonZeros());
}

}  // namespace ddem
