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
//   eps_i <- M_i tau_i + N_i eps_i,   tau_i = sum_c r sym(n (x) f_c) (the unnormalised stress sum)
//   lagged:        eps = S_p sigma                 M = S_p / A_i,             N = 0
//   relaxed:       eps += beta (S_p sigma - eps)   M = beta S_p / A_i,        N = (1 - beta) I
//   block_jacobi:  (I + S_p B_i) eps = S_p sigma^0, sigma^0 = sigma + B_i eps_old:
//                  M = (I + S_p B_i)^-1 S_p / A_i,  N = (I + S_p B_i)^-1 S_p B_i
//   equilibrated:  the strains of the static balance at every step, all particles together
//                  (solve/strain_condensation.hpp); (M, N) are block_jacobi's, its diagonal part.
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

/// Particle compliance S_p in the scene's plane reading (no singularity at nu_p = 0.5).
Mat3 particle_compliance(double ep, double nu_p, Plane plane);

/// The particle stiffness C_p: the pseudo-inverse of S_p (which is singular at nu_p = 0.5 in
/// plane strain, volumetric strain then carrying no energy). Strain energy A eps.C_p.eps / 2.
Mat3 particle_stiffness(const Mat3& compliance);

/// n.eps.n and t.eps.n of a Voigt strain e for the unit bond direction n.
inline double strain_nn(double nx, double ny, const double* e) {
  return e[0] * nx * nx + e[1] * ny * ny + e[2] * nx * ny;
}
inline double strain_tn(double nx, double ny, const double* e) {
  return nx * ny * (e[1] - e[0]) + 0.5 * e[2] * (nx * nx - ny * ny);
}

/// Adds a bond's contribution s sym(n (x) c) to a stress sum tau, from its dyad sym(n (x) c)
/// (physics/bond_law.hpp) and the arm length s.
inline void add_stress(double* tau, double s, const double* dyad) {
  tau[0] += s * dyad[0];
  tau[1] += s * dyad[1];
  tau[2] += s * dyad[2];
}

/// B_i's contribution of one bond (rest direction n, stiffnesses kn, kt times thickness):
/// B += (r^2 / A) [kn (n n)(n n) + kt sym(n t) sym(n t)] as a Voigt map e -> s.
void add_self_stiffness(Mat3& b, double r2_over_area, double nx, double ny, double kn, double kt);

/// The update matrices (M, N) of a scheme for one particle (see above).
void strain_update_matrices(StrainScheme scheme, const Mat3& compliance, const Mat3& self,
                            double area, double beta, Mat3& m, Mat3& n);

/// Spectral radius of the lagged iteration's uniform mode for one particle, 2 S_p B_i: the
/// hexagonal-packing estimate of design.md §3 item 4 (exact there).
double lagged_spectral_radius(const Mat3& compliance, const Mat3& self);

/// Safe relaxation factor for the relaxed scheme: beta = 1 / (1 + rho), half the bound
/// 2 / (1 + rho) of design.md §3, with rho the largest lagged_spectral_radius.
double safe_relaxation(double rho);

}  // namespace ddem
