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
// The stepper balances the strains at every step (balance()): from the stress sums tau of its
// bond loop, conjugate gradients on K(x) z = D^{1/2} tau0(x), preconditioned by this factor and
// warm-started from the last strains. For small-strain kinematics K(x) = K and tau is affine in
// (x, eps) with exactly this H, so the first iterate is the balance to round-off (one solve and
// one bond loop, as the plain defect correction z <- z + K^{-1} (D^{1/2} tau - z)). For finite
// kinematics K(x) holds the current bond directions: K is then only a preconditioner. The plain
// correction is a fixed-point iteration with rate |I - K^{-1} K(x)|, which exceeds 1 once bonds
// turn far from their rest directions (a kt = 0 strip of soft discs under a 1.3 % shear pulse
// diverged that way: tests/solve/test_ddem_dynamics.cpp); conjugate gradients converge for any
// configuration, as K(x) is symmetric positive definite (tau is minus the strain gradient of
// the bond energy, physics/ddem.hpp), and a balance that needs many iterations refactors K at
// the current geometry.
//
// Energy: the strains then minimise W(x, eps) = U_bonds + sum A_i eps.C_p.eps / 2 at every step,
// so the forces are -dW*/dx of the condensed potential W*(x) = min_eps W (envelope theorem):
// a conservative system, integrated by the leapfrog, which conserves its discrete invariant.
// W* <= U_bonds(x, 0) as quadratic forms, so the condensed stiffness is below DEM's and DEM's
// critical step is safe for it (solve/critical_dt.hpp).
#include <Eigen/SparseCore>
#include <cstdint>
#include <functional>
#include <vector>

#include "solve/system.hpp"

namespace ddem {

/// The symmetric strain matrix a StrainCondensation factorises, in the compliance form above:
/// identity I + hessian H^, H^ = D^{1/2} H D^{1/2}. The default is the balance's K = I + H^;
/// critical_dt factorises the relaxed and lagged schemes' period-doubling matrix
/// (solve/critical_dt.hpp). balance(), correct() and residual() need the default.
struct StrainMatrix {
  double identity = 1, hessian = 1;
  bool is_balance() const { return identity == 1 && hessian == 1; }
};

class StrainCondensation {
 public:
  /// What stands for K^{-1}: its sparse Cholesky factor (the equilibrated scheme: exact in the
  /// linear regime), or the inverse of its 3x3 diagonal blocks (no fill, for the initial balance
  /// of the other schemes, which need no factor of their own).
  enum class Preconditioner { factor, block_diagonal };

  /// Assembles and factorises K (or `matrix`) for a DDEM system (rest geometry). Throws
  /// std::logic_error for a system without strains, NumericalError where the matrix fails its
  /// Cholesky factorisation (not positive definite to double precision).
  explicit StrainCondensation(const System& s, Preconditioner kind = Preconditioner::factor,
                              StrainMatrix matrix = {});

  /// Factorises K again at the current bond directions (finite kinematics; the same pattern and
  /// order): balance() does it when the rest-geometry factor has become a poor preconditioner.
  void refactor(const System& s);

  /// One defect correction from the system's tau (the stress sums of the last force evaluation
  /// with the system's current strains, z = D^{-1/2} eps, least squares where D is singular);
  /// writes the new strains into s.strain. Returns the largest |change of eps|.
  double correct(System& s);

  /// Balances the strains with the current positions to a relative residual `tolerance`
  /// (max |r| <= tolerance max |z|, r = D^{1/2} tau - z), or to the round-off floor of r where
  /// that is larger (bond strains so small that the rounding of the coordinates, differences of
  /// which make h and u_t, limits the residual): conjugate gradients on
  /// K(x) z = D^{1/2} tau0(x), preconditioned by the rest-geometry factor, from the system's
  /// strains. On entry s.tau holds the stress sums of the current strains; `evaluate` recomputes
  /// them (and the forces) for s.strain. On return the strains meet the tolerance and s.tau and
  /// the forces are theirs. Returns the evaluations made (small-strain kinematics: K(x) = K,
  /// the first one is exact). A balance that has not converged after 20 evaluations
  /// refactors K at the current bond directions once and goes on from there (bonds turned far
  /// from their rest directions). Throws NumericalError after max_evaluations.
  int balance(System& s, const std::function<void()>& evaluate, double tolerance,
              int max_evaluations);

  /// Relative residual of the balance after the forces of the current strains were computed:
  /// max |D^{1/2} tau - z| / max |z| (0 for zero strains). Round-off for small-strain
  /// kinematics; of the order of the bond rotations times the last correction for finite ones.
  double residual(const System& s);

  /// eps = D^{1/2} F^{-1} D^{1/2} tau0 for an arbitrary tau0 (3 per particle), F the matrix
  /// factored: with K, eps = (I + D H)^{-1} D tau0, the balanced strains of a strain-free stress
  /// sum (critical_dt uses it for the condensed operators).
  void balanced_strains(const std::vector<double>& tau0, std::vector<double>& eps) const;

  std::size_t n_particles() const { return root_.size(); }
  /// Non-zeros of the Cholesky factor (cost of a solve ~ 4 nnz flops).
  long factor_nonzeros() const;
  /// Bytes of its arrays (the factor, the blocks of D^{1/2} and the solve's work vectors).
  std::size_t bytes() const;

 private:
  void load(const System& s);
  void factorize(const System& s, bool current);
  // r = D^{1/2} tau - z (permuted order, z given); returns max |r|.
  double imbalance(const System& s, const double* z, double* r) const;
  // s.strain = D^{1/2} z.
  void store(System& s, const double* z) const;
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
  Preconditioner kind_;
  StrainMatrix matrix_;
  long factor_nonzeros_ = 0;
  double floor_ = 0;  ///< round-off floor of the balance residual (absolute, z units)
  std::vector<double> z_, w_;  ///< permuted order
  std::vector<double> r_, p_, q_;  ///< balance(): residual, direction, K p (permuted order)
};

/// D_i^{1/2} = (S_p / A_i)^{1/2} of every particle (above; 0 on S_p's null space), the scaling
/// eps = D^{1/2} z of the compliance form.
std::vector<Mat3> strain_scaling_roots(const System& s);

/// Hessian of the bond energy in the particle strains, H (3n x 3n), at the rest geometry or
/// (current, finite kinematics) at the current bond directions; diagonal_only: its 3x3
/// diagonal blocks alone.
Eigen::SparseMatrix<double> strain_hessian(const System& s, bool current = false,
                                           bool diagonal_only = false);

}  // namespace ddem
