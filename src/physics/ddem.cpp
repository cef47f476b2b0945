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

StrainUpdate strain_update(StrainScheme scheme, const Mat3& compliance, const Mat3& self,
                           double area, double beta) {
  double s[6], b[6];
  upper_triangle(compliance, s);
  upper_triangle(self, b);
  StrainUpdate u{};
  switch (scheme) {
    case StrainScheme::lagged:
      for (int k = 0; k < 6; ++k) u.m[k] = s[k] / area;
      break;
    case StrainScheme::relaxed:
      for (int k = 0; k < 6; ++k) u.m[k] = beta * s[k] / area;
      break;
    case StrainScheme::equilibrated:  // its per-particle part; the stepper solves the coupling
      return coupled_strain_update(s, b, area, 1.0);
    case StrainScheme::block_jacobi:
      return coupled_strain_update(s, b, area, kBlockJacobiDamping);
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
