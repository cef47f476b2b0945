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
// The upper triangle (00, 01, 02, 11, 12, 22) of a symmetric Mat3.
void upper_triangle(const Mat3& a, double* u) {
  u[0] = a[0];
  u[1] = a[1];
  u[2] = a[2];
  u[3] = a[4];
  u[4] = a[5];
  u[5] = a[8];
}

// block_jacobi's (M, X) with damping w (w = 1: the equilibrated scheme's per-particle part)
// for a particle of area A, compliance S and self-stiffness B given by their upper triangles:
// M = w (I + S B)^-1 S / A through the adjugate of I + S B (its determinant is that of
// I + S^1/2 B S^1/2, at least 1), the mean of each off-diagonal pair kept (the product is
// symmetric to round-off only), and X = A B. In closed form, without Eigen's temporaries.
StrainUpdate coupled_strain_update(const double* s, const double* b, double area, double w) {
  // P = I + S B, with S and B symmetric.
  const double p00 = 1 + s[0] * b[0] + s[1] * b[1] + s[2] * b[2];
  const double p01 = s[0] * b[1] + s[1] * b[3] + s[2] * b[4];
  const double p02 = s[0] * b[2] + s[1] * b[4] + s[2] * b[5];
  const double p10 = s[1] * b[0] + s[3] * b[1] + s[4] * b[2];
  const double p11 = 1 + s[1] * b[1] + s[3] * b[3] + s[4] * b[4];
  const double p12 = s[1] * b[2] + s[3] * b[4] + s[4] * b[5];
  const double p20 = s[2] * b[0] + s[4] * b[1] + s[5] * b[2];
  const double p21 = s[2] * b[1] + s[4] * b[3] + s[5] * b[4];
  const double p22 = 1 + s[2] * b[2] + s[4] * b[4] + s[5] * b[5];
  // Its adjugate: P^-1 = adj(P) / det P.
  const double a00 = p11 * p22 - p12 * p21, a01 = p02 * p21 - p01 * p22, a02 = p01 * p12 - p02 * p11;
  const double a10 = p12 * p20 - p10 * p22, a11 = p00 * p22 - p02 * p20, a12 = p02 * p10 - p00 * p12;
  const double a20 = p10 * p21 - p11 * p20, a21 = p01 * p20 - p00 * p21, a22 = p00 * p11 - p01 * p10;
  const double det = p00 * a00 + p01 * a10 + p02 * a20;
  // adj(P) S, scaled by w / (A det P).
  const double q00 = a00 * s[0] + a01 * s[1] + a02 * s[2];
  const double q01 = a00 * s[1] + a01 * s[3] + a02 * s[4];
  const double q02 = a00 * s[2] + a01 * s[4] + a02 * s[5];
  const double q10 = a10 * s[0] + a11 * s[1] + a12 * s[2];
  const double q11 = a10 * s[1] + a11 * s[3] + a12 * s[4];
  const double q12 = a10 * s[2] + a11 * s[4] + a12 * s[5];
  const double q20 = a20 * s[0] + a21 * s[1] + a22 * s[2];
  const double q21 = a20 * s[1] + a21 * s[3] + a22 * s[4];
  const double q22 = a20 * s[2] + a21 * s[4] + a22 * s[5];
  const double f = w / (area * det), h = 0.5 * f;
  StrainUpdate u;
  u.m[0] = f * q00;
  u.m[1] = h * (q01 + q10);
  u.m[2] = h * (q02 + q20);
  u.m[3] = f * q11;
  u.m[4] = h * (q12 + q21);
  u.m[5] = f * q22;
  for (int k = 0; k < 6; ++k) u.x[k] = area * b[k];
  return u;
}

}  // namespace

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
