#include "physics/ddem.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace ddem {
namespace {
using M3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
M3 to_eigen(const Mat3& m) { return Eigen::Map<const M3>(m.data()); }
Mat3 from_eigen(const M3& m) {
  Mat3 out;
  Eigen::Map<M3>(out.data()) = m;
  return out;
}
}  // namespace

Mat3 particle_compliance(double ep, double nu, Plane plane) {
  const double g = 2 * (1 + nu) / ep;  // gamma_xy = 2 (1 + nu) / E sigma_xy, both readings
  if (plane == Plane::plane_stress) return {1 / ep, -nu / ep, 0, -nu / ep, 1 / ep, 0, 0, 0, g};
  const double a = (1 - nu * nu) / ep, b = -nu * (1 + nu) / ep;
  return {a, b, 0, b, a, 0, 0, 0, g};
}

Mat3 particle_stiffness(const Mat3& compliance) {
  const Eigen::SelfAdjointEigenSolver<M3> eig(to_eigen(compliance));
  const Eigen::Vector3d l = eig.eigenvalues();
  Eigen::Vector3d inv = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k)  // the singular direction of nu_p = 0.5: rounded to ~1e-16 l_max
    if (l[k] > 1e-12 * l.cwiseAbs().maxCoeff()) inv[k] = 1 / l[k];
  return from_eigen(eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose());
}

namespace {
// The upper triangle of a symmetric matrix, from the mean of it and its transpose (the products
// that form it are symmetric to round-off only).
void upper_triangle(const M3& a, double* u) {
  u[0] = a(0, 0);
  u[1] = 0.5 * (a(0, 1) + a(1, 0));
  u[2] = 0.5 * (a(0, 2) + a(2, 0));
  u[3] = a(1, 1);
  u[4] = 0.5 * (a(1, 2) + a(2, 1));
  u[5] = a(2, 2);
}
}  // namespace

StrainUpdate strain_update(StrainScheme scheme, const Mat3& compliance, const Mat3& self,
                           double area, double beta) {
  const M3 s = to_eigen(compliance);
  StrainUpdate u{};
  switch (scheme) {
    case StrainScheme::lagged:
      upper_triangle(s / area, u.m);
      break;
    case StrainScheme::relaxed:
      upper_triangle(beta * s / area, u.m);
      break;
    case StrainScheme::equilibrated:  // its per-particle part; the stepper solves the coupling
    case StrainScheme::block_jacobi: {
      const M3 b = to_eigen(self);
      const M3 inv = (M3::Identity() + s * b).inverse();  // I + S B: eigenvalues >= 1
      const double w = scheme == StrainScheme::block_jacobi ? kBlockJacobiDamping : 1.0;
      upper_triangle(w * inv * s / area, u.m);
      upper_triangle(area * b, u.x);
      break;
    }
  }
  return u;
}

double strain_update_carry(StrainScheme scheme, double beta) {
  switch (scheme) {
    case StrainScheme::relaxed:
      return 1 - beta;
    case StrainScheme::block_jacobi:
      return 1 - kBlockJacobiDamping;
    case StrainScheme::lagged:
    case StrainScheme::equilibrated:
      break;
  }
  return 0.0;
}

double lagged_spectral_radius(const Mat3& compliance, const Mat3& self) {
  const M3 a = 2 * to_eigen(compliance) * to_eigen(self);
  return a.eigenvalues().cwiseAbs().maxCoeff();
}

double safe_relaxation(double rho) { return 1 / (1 + rho); }

}  // namespace ddem
