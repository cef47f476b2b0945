#pragma once
// Static condensation of the DDEM particle strains (physics/ddem.hpp), the engine of the
// `equilibrated` strain scheme and of the coupled critical step.
//
// With the positions held, the bond energy is a quadratic function of the strains, and the
// particle strains of a static balance eps = S_p sigma(eps) solve the linear system
//   (I + D H) eps = D tau0,   D = blockdiag(S_p / A_i),   tau0 = tau(x, eps = 0),
// where H (3n x 3n, PSD) is the Hessian of the bond energy in the strains at the rest geometry:
// per bond, H_pq += r_p r_q [kn g_nn g_nn^T + kt g_tn g_tn^T] for p, q in {i, j}, with
// g_nn: e -> n.e.n, g_tn: e -> t.e.n (H_ii = A_i B_i of physics/ddem.hpp). The compliance form
// stays regular at nu_p = 0.5 (S_p singular in plane strain): with eps = D^{1/2} z the system
// is symmetric positive definite,
//   K z = D^{1/2} tau0,   K = I + D^{1/2} H D^{1/2}   (eigenvalues >= 1),
// factorised once: sparse Cholesky K = P^T L L^T P in an order of the particle graph (each
// particle's 3 unknowns kept together), METIS nested dissection or AMD, whichever leaves fewer
// factor blocks (5e4-disc tiled cell: nested dissection, 9.76M scalar non-zeros against 11.26M
// for AMD's scalar order; seed sample: AMD, 51k). L is then kept as dense 3x3 blocks by block
// column (one row index per 9 values, the diagonal blocks apart) for the two triangular sweeps
// of every step, which run on 3-vectors in the permuted order (the permutation folded into the
// gathers of D^{1/2} tau and z). The sweeps read L twice per step and are bound by memory
// bandwidth: measured at 5e4 discs 24-26 ms per solve against 30-35 ms for CHOLMOD's
// (supernodal or simplicial, METIS order) and 42 ms for the former scalar Eigen solve (AMD).
// The stepper keeps z and, from the stress
// sums tau(x, eps_old) of its bond loop, corrects it as a defect correction:
//   z <- z + K^{-1} (D^{1/2} tau(x, eps_old) - z),   eps = D^{1/2} z.
// For small-strain kinematics tau is affine in (x, eps) with exactly this H, so one correction
// gives the balance to round-off; for finite kinematics H is the rest-geometry Hessian and one
// correction per step leaves a residual of the order of the geometric nonlinearity (strain
// times the correction), carried to the next step (warm start). (Repeating the correction
// within the step was tried: it does not change the finite-kinematics energy drift, which comes
// from the finite DDEM bond law itself, see tests/solve/test_ddem_dynamics.cpp.)
//
// Energy: the strains then minimise W(x, eps) = U_bonds + sum A_i eps.C_p.eps / 2 at every step,
// so the forces are -dW*/dx of the condensed potential W*(x) = min_eps W (envelope theorem):
// a conservative system, integrated by the leapfrog, which conserves its discrete invariant.
// W* <= U_bonds(x, 0) as quadratic forms, so the condensed stiffness is below DEM's and DEM's
// critical step is safe for it (solve/critical_dt.hpp).
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "solve/system.hpp"

namespace ddem {

class StrainCondensation {
 public:
  /// Assembles and factorises K for a DDEM system (rest geometry). Throws std::logic_error for a
  /// system without strains.
  explicit StrainCondensation(const System& s);

  /// One defect correction from the system's tau (the stress sums of the last force evaluation
  /// with the system's current strains, z = D^{-1/2} eps, least squares where D is singular);
  /// writes the new strains into s.strain. Returns the largest |change of eps|.
  double correct(System& s);

  /// Relative residual of the balance after the forces of the current strains were computed:
  /// max |D^{1/2} tau - z| / max |z| (0 for zero strains). Round-off for small-strain
  /// kinematics; of the order of the bond rotations times the last correction for finite ones.
  double residual(const System& s);

  /// eps = (I + D H)^{-1} D tau0 for an arbitrary tau0 (3 per particle): the balanced strains of
  /// a strain-free stress sum (critical_dt uses it for the condensed operator).
  void balanced_strains(const std::vector<double>& tau0, std::vector<double>& eps) const;

  std::size_t n_particles() const { return root_.size(); }
  /// Non-zeros of the Cholesky factor (cost of a solve ~ 4 nnz flops).
  long factor_nonzeros() const;

 private:
  void load(const System& s);
  // L y = w then L^T x = y, in place on w (permuted order, 3 per particle).
  void solve_in_place(double* w) const;
  std::vector<Mat3> root_;       ///< D_i^{1/2}, particle order
  std::vector<Mat3> pinv_root_;  ///< pseudo-inverse of D_i^{1/2}, particle order
  std::vector<std::int32_t> slot_;  ///< particle i's block in elimination order
  // L in 3x3 blocks: block column J's diagonal block (lower triangle: l00 l10 l11 l20 l21 l22)
  // in diag_[6J..], its off-diagonal blocks k in [col_[J], col_[J + 1]) at block rows row_[k]
  // (> J), row-major in off_[9k..].
  std::vector<double> diag_;
  std::vector<std::int64_t> col_;
  std::vector<std::int32_t> row_;
  std::vector<double> off_;
  long factor_nonzeros_ = 0;
  std::vector<double> z_, w_;  ///< permuted order
};

/// Hessian of the bond energy in the particle strains, H (3n x 3n), at the rest geometry.
Eigen::SparseMatrix<double> strain_hessian(const System& s);

}  // namespace ddem
