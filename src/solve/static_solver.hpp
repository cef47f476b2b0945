#pragma once
// The linear static problem of a bonded-disc network about its stress-free reference state
// (design.md §5, "static periodic homogenisation"): the exact equilibrium of the linearised
// bond law, found with a sparse direct factorisation, so no iteration tolerance decides a result.
//
// Model: every bond is physics/bond_law.hpp's linear_bond(): with q = (u_i, v_i, theta_i, u_j,
// v_j, theta_j) its stretch is g_n . q and its slip g_t . q, its energy (kn (g_n.q)^2 +
// kt (g_t.q)^2) / 2 (kn, kt times the thickness). The rest direction n0 and the contact arms come
// from the reference configuration (System::rest when kt > 0; the reference branch vector when
// kt = 0, which has no rotations). K = sum_b P_b^T K_b P_b is assembled once and factorised once;
// any number of loads are then solved with that factorisation.
//
// Unknowns: (u_x, u_y[, theta when kt > 0]) per particle that carries load, displacements from
// the reference positions (m) and rotations (rad, counter-clockwise); DDEM adds the particle
// strains (below). A dem material adds nothing: no strain unknown, array or loop.
//
// DDEM (material.model == ddem; physics/ddem.hpp, design.md §3): every active particle carries a
// uniform Voigt strain eps_i = (xx, yy, gamma), part of the same linear problem (no iteration,
// no tolerance). A bond's linearised effective stretch and slip are
//   du_n = g_n . q - r_i n.eps_i.n - r_j n.eps_j.n   (h_eff = -du_n),
//   du_t = g_t . q - r_i t.eps_i.n - r_j t.eps_j.n,
// and the particle law is eps_i = S_p sigma_i with A_i sigma_i = -dU_bonds/d eps_i (A_i =
// System::particle_area: pi r_i^2 t, or that over (1 - n) with ParticleArea::porosity_scaled).
// Formulation: S_p is symmetric PSD, S_p = sum_k lambda_k v_k v_k^T. The particle law forces
// eps_i into range(S_p), so eps_i = sum_{lambda_k > 0} c_ik v_k exactly, and in the coordinates
// c_ik the law reads A_i c_ik / lambda_k + dU_bonds/dc_ik = 0: the stationarity of
//   U_bonds(u, eps(c)) + sum_i sum_k A_i c_ik^2 / (2 lambda_k),
// a symmetric positive definite problem (after the zero-energy modes) solved by the same
// factorisation as DEM (below). It is the strain-energy form A_i eps.C_p.eps / 2 written without inverting S_p:
// for plane-strain nu_p = 0.5 S_p has the volumetric null vector (1, 1, 0) (incompressible
// particles), that direction gets no unknown (eps_i stays isochoric) and nothing is singular.
// strain_rank() unknowns per particle: 3, or 2 in that case (an eigenvalue <= 1e-12 of the
// largest counts as zero: nu_p within 1e-12 of 0.5). Cost: 3 more unknowns per particle, so
// about (unknowns per particle)^2 times the fill of L: measured on 10^4 discs 4.1x DEM's with
// kt > 0 (6 vs 3), 6.3x with kt = 0 (5 vs 2), and 10-13x the factorisation time. Why not
// eliminate eps per particle: eps_i and eps_j meet in every bond, so the strains are coupled
// through the network and an exact elimination is a global Schur complement (dense); why not
// the non-symmetric compliance form [K_uu K_ue; S_p K_eu, A + S_p K_ee] with sparse LU: twice
// the work and storage of LDL^T, no pivot check for floppy clusters, and the same result.
//
// Two kinds of boundary:
//  * Periodic homogenisation (StaticBoundary::prescribed empty; the sample must be periodic in
//    x AND y). A macroscopic displacement gradient G is imposed through the periodic images
//    exactly as System::set_cell moves them: the image of j at (img_x Lx, img_y Ly) is displaced
//    by u_j + G (img_x Lx, img_y Ly). The unknowns u are then the particle displacements in that
//    convention (affine part plus fluctuation; the image shift carries the load), and the result
//    can be applied to a System with set_cell(G) (apply_solution).
//  * Prescribed displacements (StaticBoundary::prescribed non-empty; any periodicity, e.g. a strip
//    periodic in y with its end layers prescribed). The listed particles get prescribed (u_x, u_y)
//    and, when kt > 0 and prescribe_rotation, a prescribed rotation; everything else is solved
//    for. Periodic axes, if any, still shift their images by G (img_x Lx, img_y Ly), so an affine
//    field u = G X can be imposed on a periodic strip consistently.
//
// Zero-energy modes are removed explicitly (no artificial springs) and reported (ZeroEnergyModes):
//  1. particles with fewer than two bonds are removed with their bond, iteratively (a dangling
//     disc carries no force at equilibrium, whatever its position); prescribed particles are never
//     removed;
//  2. clusters not connected to the load-bearing network are removed: in periodic mode every
//     connected component but the largest, in prescribed mode every component without a
//     prescribed particle (such a cluster carries no force and would be free to move);
//  3. rigid translations (periodic mode only): the displacement of one particle, the anchor, is
//     fixed to zero; the equilibrium is invariant to it (only differences and image shifts enter);
//  4. free rotations when kt = 0: the model has no rotation degrees of freedom at all.
// Removed particles are given the displacement (and rotation) that leaves their bond unstressed,
// so apply_solution yields an equilibrium state of the whole System (DDEM: a removed particle
// carries no force, so its strain is zero; a dangling one is placed so that its bond's
// effective stretch and slip, which include the neighbour's strain, vanish). The prescribed
// particles of a DDEM sample have prescribed centres (and rotations) but solved strains: the
// strain is the particle's own response to its bond forces.
//  5. mechanisms (floppy modes the rules above cannot see: chains of two-bond discs when kt = 0,
//     or extended ones such as the sliding rows of a square lattice): detected by near-zero
//     pivots of the factorisation. A zero-energy fluctuation of a PSD energy is a null vector
//     of the whole quadratic form, hence K_fk m = 0: no prescribed displacement and no imposed
//     macroscopic strain works on it, and the equilibrium's bond forces and stress are unique.
//     So they are deflated, not refused: the null space of K is found by block inverse
//     iteration on K + eps D (D = diag K, eps = 1e-10) with a Rayleigh-Ritz test, and each load
//     is solved by projected iterative refinement on that factorisation to round-off, giving
//     the solution with no mechanism component (K^+ f). Each load is checked to do no work on
//     the mechanisms (else NumericalError: no equilibrium); they are reported (count and
//     particles). A network without mechanisms keeps the exact direct solve.
//
// Stress: Love–Weber average of the linear bond forces over the reference configuration,
// sigma = (1 / (A t)) sum sym(l0 (x) f_i), tension positive, A the reference area of
// measure/stress.hpp's rule (box area; periodic axes and walled axes alike at G = 0). It equals
// average_stress() of the displaced System to first order in the load.
//
// Factorisation (what was chosen and why; `ddem bench --static-only`, bench's random-tiled
// samples, one core of a 2-core machine shared with other jobs, so every figure carries the load
// average; "before" is Eigen's SimplicialLDLT with AMD on the whole K):
//  * Fast path: CHOLMOD's supernodal L L^T (SuiteSparse; dense BLAS kernels on supernodes) in a
//    METIS nested-dissection order of the particle graph, each particle's unknowns kept together
//    (a graph 2-6 times smaller than K's, whose separators are whole particles). Taken when K is
//    positive definite and every pivot d_k = L_kk^2 passes the near-zero test above, the test
//    the LDL^T pivots get (in the same order they are the same numbers).
//    Where the time went before (load 1.9): DEM 1e5 discs kt > 0 6.5 s = assembly 0.8 +
//    factorisation 5.5 + solve 0.2; DDEM 1e4 kt > 0 3.35 s = 0.1 + 3.15 + 0.06: the
//    factorisation. Nested dissection halves its flops against AMD (DEM kt > 0 1e5: nnz(L)
//    2.7e7 -> 2.4e7, 1.3e10 -> 6.5e9 flops; DDEM kt > 0 1e4: 9.9e6 -> 8.8e6, 6.4e9 -> 4.1e9);
//    supernodal kernels on Debian's reference BLAS do them ~1.5x faster than SimplicialLDLT
//    (DDEM 1e4, same order: 1.8 s -> 1.2 s), on OpenBLAS (one thread) another 2-3x (1.2 ->
//    0.55-0.6 s). After (load ~3): DEM 1e5 kt > 0 3.2 s (assembly 0.7, ordering 0.67 of which
//    METIS 0.47, numeric factorisation 1.76, solve 0.1), kt = 0 1.8 s (before 2.1); DDEM 1e4 kt > 0 0.76 s
//    (0.09, 0.05, 0.58, 0.03), kt = 0 0.51 s (before 1.84). Same load for both (6, both
//    binaries back to back): DEM 1e5 9.2 -> 6.0 s (kt > 0), 3.4 -> 3.3 s (kt = 0); DDEM 1e4
//    3.7 -> 2.0 s (kt > 0, 1.2 cpu-s), 2.9 -> 1.4 s (kt = 0, 0.9 cpu-s).
//  * Else (a mechanism: L L^T meets a non-positive or near-zero pivot) the LDL^T path,
//    unchanged: SimplicialLDLT with AMD exposes every pivot, counts the near-zero ones and
//    deflates the mechanisms as item 5 says, or refuses a floppy network (NumericalError). A
//    network with mechanisms costs one failed L L^T more than before. StaticOptions::supernodal
//    = false takes this path for every network (tests compare the two paths to round-off).
//  * Tried, not kept: Eigen's SimplicialLDLT with METIS ordering (DDEM 1e4: 1.8 s against
//    2.9 s with AMD, 1.5x the supernodal time); CHOLMOD's own METIS / NESDIS ordering of the dof
//    graph (the same fill as the particle graph's order, 5-10x the ordering time); larger
//    supernode relaxation (no gain beyond the noise); the LDL^T path in nested-dissection order
//    with the supernodal factor of K + eps D for the deflation (no clear gain on 8000-disc
//    cells with mechanisms, and results of a near-floppy kt = 0 cell moved by 3e-9 relative,
//    within its conditioning but not worth it). Not tried: PCG on the strains preconditioned by
//    the DEM factor (the direct solve already meets the 1 s target and stays exact).
//
// Ownership: the solver copies what it needs from the Sample and Material; it holds its
// factorisation, so solve() may be called many times, also concurrently (it is const and keeps no
// mutable state: each supernodal solve has its own CHOLMOD workspace). Cost: O(N) assembly,
// nested-dissection ordered supernodal Cholesky (about N log N fill and N^1.5 flops in 2D).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "physics/material.hpp"
#include "sample/sample.hpp"
#include "solve/stress2.hpp"
#include "solve/system.hpp"

namespace ddem {

struct StaticBoundary {
  /// Particles with prescribed motion; empty: periodic homogenisation. Indices into the sample,
  /// unique; fixed particles of the Sample are NOT implied (the static solver ignores
  /// Sample::fixed: the boundary is exactly what is listed here).
  std::vector<std::int32_t> prescribed;
  /// When kt > 0: also prescribe the rotation of the prescribed particles (else it is solved for).
  bool prescribe_rotation = true;
};

struct StaticOptions {
  /// A pivot d_k of the LDL^T factorisation with d_k <= near_zero_pivot * K_kk (its own
  /// diagonal entry) marks a zero-energy mode left in the system. Round-off pivots of a truly
  /// singular system are ~1e-16 .. 1e-13 of the diagonal; a rigid network's smallest relative
  /// pivots are ~1 / log(N) (2D) times the smallest stiffness ratio (kt/kn for rotations),
  /// far above the default.
  double near_zero_pivot = 1e-10;
  /// The fast path (supernodal L L^T, header): false takes the LDL^T path for every network
  /// (for tests that compare the two, and as a fallback).
  bool supernodal = true;
};

/// What was removed from the linear system, and why (see the header comment).
struct ZeroEnergyModes {
  std::vector<std::int32_t> dangling_particles;  ///< fewer than 2 bonds (iteratively), ascending
  std::vector<std::int32_t> isolated_particles;  ///< in clusters cut off from the load path
  std::size_t removed_bonds = 0;                 ///< bonds of the removed particles
  std::int32_t anchor = -1;          ///< periodic mode: particle with zero displacement; else -1
  std::size_t rigid_translations = 0;  ///< 2 in periodic mode (the anchor's u_x, u_y), else 0
  std::size_t free_rotations = 0;      ///< particles without a rotation dof: all when kt = 0
  std::size_t active_particles = 0;    ///< particles left in the load-bearing network
  std::size_t active_bonds = 0;
  /// Load-free mechanisms (floppy modes, e.g. chains of two-bond discs when kt = 0) found by the
  /// factorisation and deflated; they carry no load, so the moduli are unaffected.
  std::size_t mechanisms = 0;
  std::vector<std::int32_t> mechanism_particles;  ///< particles that move in them, ascending
};

/// One load case.
struct StaticLoad {
  /// Displacement gradient G: shifts periodic images by G (img_x Lx, img_y Ly); in periodic mode
  /// it is the macroscopic strain imposed (G = (xx, xy; yx, yy) = grad u).
  CellGradient gradient;
  /// Prescribed mode: one value per StaticBoundary::prescribed particle, same order (ux, uy in m,
  /// theta in rad, theta ignored unless the rotation is prescribed). Empty: the affine field of
  /// `gradient`, u = G X (X the reference centre) and theta = (G.yx - G.xy) / 2 (its spin).
  std::vector<double> ux, uy, theta;
};

struct StaticSolution {
  CellGradient gradient;
  std::vector<double> ux, uy;  ///< per particle (m), all particles (removed ones: see header)
  std::vector<double> theta;   ///< per particle (rad); empty when kt = 0
  /// DDEM: Voigt particle strain (xx, yy, gamma), 3 per particle (removed ones: 0); empty for dem.
  std::vector<double> strain;
  Stress2 stress;              ///< Love–Weber average of the linear bond forces (Pa)
  /// Prescribed mode: force (N) and moment (N m) the support exerts on each prescribed particle
  /// (= minus the sum of its bond forces), in StaticBoundary::prescribed order; empty otherwise.
  std::vector<double> rx, ry, rm;
};

class StaticSolver {
 public:
  /// Assembles and factorises. Throws InputError for an invalid boundary (prescribed index out
  /// of range or repeated; no prescribed particle on a sample not periodic in both x and y), for
  /// an invalid material (kn <= 0, kt < 0, thickness <= 0; ddem: ep <= 0, nu_p outside [0, 0.5]),
  /// NumericalError for a singular network (see header).
  StaticSolver(const Sample& sample, const Material& material, const StaticBoundary& boundary = {},
               const StaticOptions& options = {});
  /// The same from a System's reference configuration (x0, its rest state and constants; the
  /// state it has advanced to is not read), built from a valid material: a caller that has the
  /// System already builds no second one.
  StaticSolver(const System& system, const StaticBoundary& boundary = {},
               const StaticOptions& options = {});
  ~StaticSolver();
  StaticSolver(StaticSolver&&) noexcept;
  StaticSolver& operator=(StaticSolver&&) noexcept;

  /// Solves one load. Throws InputError when the prescribed values do not match the boundary.
  StaticSolution solve(const StaticLoad& load) const;
  /// Solves several loads with one multi-column back-substitution.
  std::vector<StaticSolution> solve(const std::vector<StaticLoad>& loads) const;

  const ZeroEnergyModes& modes() const;
  std::size_t n_dofs() const;            ///< unknowns of the factorised system
  /// DDEM: strain unknowns per active particle (rank of S_p: 3, or 2 for plane-strain
  /// nu_p = 0.5); 0 for dem.
  int strain_rank() const;
  std::size_t n_nonzeros_factor() const; ///< nonzeros of L (fill), for cost reports
  double assembly_seconds() const;       ///< wall time of the constructor's assembly
  double factorisation_seconds() const;  ///< wall time of the constructor's factorisation
  /// The part of factorisation_seconds() spent on the fill-reducing ordering and the symbolic
  /// analysis.
  double ordering_seconds() const;
  bool periodic_mode() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Puts a solution into a System built from the same sample: x = x0 + u, theta (with its
/// cos/sin), the DDEM particle strains (when both carry them) and set_cell(gradient).
/// Velocities are untouched.
void apply_solution(const StaticSolution& solution, System& system);

}  // namespace ddem
