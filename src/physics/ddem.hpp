#pragma once
// DDEM: deformable discs (design.md §3). Each particle carries a uniform in-plane strain eps_i
// driven by its average stress; the strain moves the particle boundary and so the bond
// kinematics. This file states that model: the particle compliance, the strain's effect on a
// bond, the particle stress, and the strain update schemes.
//
// Voigt form, one convention everywhere: strain e = (eps_xx, eps_yy, gamma_xy = 2 eps_xy),
// stress s = (sig_xx, sig_yy, sig_xy), tension positive; C maps e -> s, S = C^-1 maps s -> e.
//
// Kinematics (design.md §3 item 3), with n the bond direction i -> j and t = (-n_y, n_x):
//   h_eff  = h   + r_i (n.eps_i.n) + r_j (n.eps_j.n)
//   ut_eff = u_t - r_i (t.eps_i.n) - r_j (t.eps_j.n)
// Particle stress (item 1): sigma_i = (1/A_i) sym( sum_c s_ic (x) f_ic ), s_ic = r_i n (and
// s_jc = -r_j n), A_i = pi r_i^2 t, or A_i / (1 - n) with the porosity-scaled option, with
// f_ic = -F_n n + F_t t the contact force (for the finite law, without the force parts that
// come from the direction dependence of h_eff and ut_eff: they are second order and not work
// conjugate). These two are work conjugate in every configuration: sigma_i A_i = -dU_bonds/d eps_i,
// which makes the equilibrated scheme's balance the minimum of the energy (a symmetric problem).
//
// Strain update (item 4), applied once per step after the forces, for every particle:
//   eps_i <- M_i (tau_i + X_i eps_i) + c eps_i,   tau_i = sum_c r sym(n (x) f_c) (the
//   unnormalised stress sum, A_i sigma_i), M_i and X_i symmetric, c the same for all particles:
//   lagged:        eps = S_p sigma                 M = S_p / A_i,        X = 0,  c = 0
//   relaxed:       eps += beta (S_p sigma - eps)   M = beta S_p / A_i,   X = 0,  c = 1 - beta
//   block_jacobi:  (I + S_p B_i) eps* = S_p sigma^0, sigma^0 = sigma + B_i eps_old, damped:
//                  eps = w eps* + (1 - w) eps_old, w = kBlockJacobiDamping:
//                  M = w (I + S_p B_i)^-1 S_p / A_i,  X = A_i B_i (tau + X eps = A_i sigma^0),
//                  c = 1 - w. M is symmetric: (I + S B)^-1 S = S (I + B S)^-1 = its transpose.
//   equilibrated:  the strains of the static balance at every step, all particles together
//                  (solve/strain_condensation.hpp); (M, X) are block_jacobi's with w = 1.
// where B_i = (r_i^2 / A_i) sum_c [kn n(x)n(x)n(x)n + kt sym(n(x)t)(x)sym(n(x)t)] is how
// particle i's own strain enters its own stress (sigma_i = sigma_i^0 - B_i eps_i), PSD.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "physics/material.hpp"

namespace ddem {

using Mat3 = std::array<double, 9>;  ///< row-major 3x3 in Voigt form
using Vec3 = std::array<double, 3>;

/// block_jacobi's damping w (above). Why: at fixed positions the undamped update is a block
/// Jacobi sweep on the strain balance K_ee eps = f, whose iteration matrix G = -D^-1 W (D the
/// particles' own blocks A_i (C_p + B_i), W the coupling through shared bonds) has its
/// eigenvalues in (-1, 1): D -+ W are sums of positive semidefinite bond terms plus A_i C_p.
/// When the bonds are much stiffer than the particles (kt/Ep or kn/Ep large) the load-carrying
/// modes (neighbours straining alike) sit at g = -1 + O(Ep/k): the strains alternate in sign
/// from step to step and decay by only O(Ep/k) per step. Under finite kinematics the turning
/// bonds pump those modes: undamped, 1.3 % shear pulses on random strips (the extreme-case
/// study ddem-strip-waves, kt/kn 3 to 100 by kn/Ep 30 to 1000) blew up at the default step in
/// all six cases with kt/Ep >= 9e3 and in none of the ten with kt/Ep <= 3e3; a refresh of B_i
/// at every step only delayed it. Damping maps g to 1 - w (1 - g): that end to -1 + 2 (1 - w), so with 0.9
/// those modes lose at least 20 % per step whatever the coupling. w = 0.99 already kept kt/kn
/// 30 and 100 at kn/Ep 1000 bounded; 0.9 is ten times that margin. Cost in the linear regime:
/// the strains trail their balance by about 1/(2w) of a step instead of 1/2, so the scheme's
/// dissipation grows by ~10 % (hex strip shear pulse, kn/Ep 1: 0.40 -> 0.43 %/mm at 0.8 dt_cr,
/// 0.10 -> 0.115 at 0.2), and the coupled critical step can only rise (seed strip, kt/kn 0,
/// kn/Ep 5, nu_p 0.45: 0.770 -> 0.863 of DEM's).
constexpr double kBlockJacobiDamping = 0.9;

/// Particle compliance S_p in the scene's plane reading (no singularity at nu_p = 0.5).
Mat3 particle_compliance(double ep, double nu_p, Plane plane);

/// The particle stiffness C_p: the pseudo-inverse of S_p (which is singular at nu_p = 0.5 in
/// plane strain, volumetric strain then carrying no energy). Strain energy A eps.C_p.eps / 2.
Mat3 particle_stiffness(const Mat3& compliance);

/// y = a x for a 3x3 matrix a (row-major).
inline void mat3_times(const Mat3& a, const double* x, double* y) {
  y[0] = a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
  y[1] = a[3] * x[0] + a[4] * x[1] + a[5] * x[2];
  y[2] = a[6] * x[0] + a[7] * x[1] + a[8] * x[2];
}

/// n.eps.n and t.eps.n of a Voigt strain e for the unit bond direction n.
inline double strain_nn(double nx, double ny, const double* e) {
  return e[0] * nx * nx + e[1] * ny * ny + e[2] * nx * ny;
}
inline double strain_tn(double nx, double ny, const double* e) {
  return nx * ny * (e[1] - e[0]) + 0.5 * e[2] * (nx * nx - ny * ny);
}

/// Adds a bond's dyad sym(n (x) c) (physics/bond_law.hpp) to a particle's sum of them: its
/// stress sum tau over its radius, as both ends of a bond add r sym(n (x) c).
inline void add_dyad(double* sum, const double* dyad) {
  sum[0] += dyad[0];
  sum[1] += dyad[1];
  sum[2] += dyad[2];
}

/// One bond's part of B_i over r^2 / A (bond direction n, stiffnesses kn, kt times
/// thickness), the same at both ends: kn g_n g_n^T + kt g_t g_t^T as a Voigt map e -> s, with
/// g_n = (nx^2, ny^2, nx ny) (n.e.n = g_n.e, and n (x) n in Voigt stress form) and
/// g_t = (-nx ny, nx ny, (nx^2 - ny^2) / 2) (t.e.n = g_t.e, and sym(n (x) t)). Symmetric: k gets
/// its upper triangle, (00, 01, 02, 11, 12, 22).
inline void bond_self_stiffness(double nx, double ny, double kn, double kt, double* k) {
  const double n0 = nx * nx, n1 = ny * ny, n2 = nx * ny;
  const double t0 = -n2, t1 = n2, t2 = 0.5 * (n0 - n1);
  k[0] = kn * n0 * n0 + kt * t0 * t0;
  k[1] = kn * n0 * n1 + kt * t0 * t1;
  k[2] = kn * n0 * n2 + kt * t0 * t2;
  k[3] = kn * n1 * n1 + kt * t1 * t1;
  k[4] = kn * n1 * n2 + kt * t1 * t2;
  k[5] = kn * n2 * n2 + kt * t2 * t2;
}

/// B_i = (r^2 / A) times the sum of its bonds' bond_self_stiffness (upper triangles), as a Mat3.
inline Mat3 self_stiffness_matrix(double r2_over_area, const double* k) {
  const double w = r2_over_area;
  return {w * k[0], w * k[1], w * k[2], w * k[1], w * k[3], w * k[4], w * k[2], w * k[4], w * k[5]};
}

/// A particle's strain update (see above): the upper triangles (00, 01, 02, 11, 12, 22) of its
/// symmetric M and X; 96 bytes, where M and N as full matrices took 144 (the update reads them
/// for every particle at every step).
struct StrainUpdate {
  double m[6];
  double x[6];
};

/// The update (M, X) of a scheme for one particle of area A with self-stiffness B (see above):
/// block_jacobi's and equilibrated's through the adjugate of I + S B, in closed form (the
/// stepper's refresh calls it for every particle every 16 steps).
StrainUpdate strain_update(StrainScheme scheme, const Mat3& compliance, const Mat3& self,
                           double area, double beta);

/// The update's c of a scheme (see above), the same for every particle.
double strain_update_carry(StrainScheme scheme, double beta);

/// eps <- M (tau + X eps) + c eps for one particle: its Voigt strain e and stress sum t.
inline void apply_strain_update(const StrainUpdate& u, double c, const double* t, double* e) {
  const double* m = u.m;
  const double* x = u.x;
  const double y0 = t[0] + x[0] * e[0] + x[1] * e[1] + x[2] * e[2];
  const double y1 = t[1] + x[1] * e[0] + x[3] * e[1] + x[4] * e[2];
  const double y2 = t[2] + x[2] * e[0] + x[4] * e[1] + x[5] * e[2];
  const double e0 = m[0] * y0 + m[1] * y1 + m[2] * y2 + c * e[0];
  const double e1 = m[1] * y0 + m[3] * y1 + m[4] * y2 + c * e[1];
  const double e2 = m[2] * y0 + m[4] * y1 + m[5] * y2 + c * e[2];
  e[0] = e0;
  e[1] = e1;
  e[2] = e2;
}

/// Spectral radius of the lagged iteration's uniform mode for one particle, 2 S_p B_i: the
/// hexagonal-packing estimate of design.md §3 item 4 (exact there).
double lagged_spectral_radius(const Mat3& compliance, const Mat3& self);

/// Safe relaxation factor for the relaxed scheme: beta = 1 / (1 + rho), half the bound
/// 2 / (1 + rho) of design.md §3, with rho the largest lagged_spectral_radius.
double safe_relaxation(double rho);

}  // namespace ddem
