#pragma once
// The state the explicit stepper advances: a Sample and a Material laid out for speed.
//
// Layout: structure of arrays, but for the forces, (fx, fy) pairs. Particles keep the sample's
// order (generators emit a spatial order, so bonds touch nearby memory); bonds are sorted by
// (i, j) so the force loop walks i monotonically. Arrays a scene does not need stay empty: no rotation arrays when kt = 0
// (design.md §7). bytes_per_particle() reports their footprint (a run's, with the stepper's own
// arrays: bytes_per_particle of solve/stepper.hpp).
//
// Time levels (leapfrog): after construction and after every Stepper::advance, positions x and
// forces f are at step n, velocities v at n - 1/2. The full-step velocity
// v_n = v_{n-1/2} + dt/2 f_n / m is derived on demand (full_step_velocity).
#include <cstdint>
#include <vector>

#include "physics/bond_law.hpp"
#include "physics/ddem.hpp"
#include "physics/material.hpp"
#include "sample/sample.hpp"

namespace ddem {

/// Macroscopic displacement gradient of the periodic cell, G = grad(u): images of a periodic
/// sample sit at (I + G) (img_x Lx, img_y Ly).
struct CellGradient {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};

struct System {
  System(const Sample& sample, const Material& material);
  /// Holds these particles at their reference positions (fixed: inv_mass = 0 and, with
  /// rotations, inv_inertia = 0), besides those held already.
  void hold(const std::vector<std::int32_t>& particles);

  std::size_t n_particles() const { return r.size(); }
  std::size_t n_bonds() const { return bi.size(); }
  bool has_rotation() const { return !theta.empty(); }
  bool has_strain() const { return !strain.empty(); }
  bool small_strain() const { return kinematics == Kinematics::small_strain; }
  double bytes_per_particle() const;

  // Reference configuration and constants
  Box box;
  std::vector<double> x0, y0, r;
  std::vector<double> mass, inv_mass;  ///< inv_mass = 0 for fixed particles
  std::vector<std::uint8_t> fixed;     ///< 1 where held at the reference position
  double kn = 0, kt = 0;               ///< bond stiffnesses times thickness (N/m)
  Kinematics kinematics = Kinematics::finite;

  // Particle state (translation)
  std::vector<double> x, y, vx, vy;
  /// Forces, interleaved: (fx, fy) of particle i at f[2i], f[2i + 1]. The bond loops add a
  /// bond's pair with one load and one store per end (solve/stepper.cpp, Pair).
  std::vector<double> f;
  double fx(std::size_t i) const { return f[2 * i]; }
  double fy(std::size_t i) const { return f[2 * i + 1]; }
  // Rotation state: only when kt > 0
  std::vector<double> theta, omega, torque, inv_inertia, cos_theta, sin_theta;

  // DDEM particle strains: only when the model is ddem (physics/ddem.hpp)
  std::vector<double> strain;          ///< Voigt strain, 3 per particle
  std::vector<double> tau;             ///< sum_c r sym(n (x) f_c), f_c the contact force (physics/ddem.hpp), of the last force evaluation, 3 per particle
  std::vector<StrainUpdate> strain_updates;  ///< eps <- M (tau + X eps) + c eps of the scheme
  double strain_carry = 0;                   ///< its c (physics/ddem.hpp)
  StrainScheme strain_scheme = StrainScheme::block_jacobi;  ///< the material's (physics/ddem.hpp)
  Mat3 compliance{};                   ///< particle compliance S_p
  double area_factor = 1;              ///< A_i = area_factor pi r_i^2 t (1 or 1/(1-n))
  double thickness = 1;
  double lagged_rho = 0;               ///< largest lagged spectral radius estimate (ddem.hpp)
  double relaxation = 0;               ///< beta used by the relaxed scheme
  /// B_i of every particle from the rest geometry (physics/ddem.hpp).
  std::vector<Mat3> self_stiffness() const;
  /// Particle area A_i used to normalise its stress.
  double particle_area(std::size_t i) const { return area_factor * M_PI * r[i] * r[i] * thickness; }

  // Bonds
  std::vector<std::int32_t> bi, bj;
  std::vector<std::int8_t> img_x, img_y;
  std::vector<double> r0;
  std::vector<TangentialRest> rest;  ///< when kt > 0 or small-strain kinematics

  /// Branch vector of bond b in the reference configuration, as reference_branch() of the
  /// sample computes it (the same arithmetic, so the same bits).
  void reference_branch(std::size_t b, double& dx, double& dy) const {
    const auto i = static_cast<std::size_t>(bi[b]), j = static_cast<std::size_t>(bj[b]);
    dx = x0[j] + img_x[b] * box.lx() - x0[i];
    dy = y0[j] + img_y[b] * box.ly() - y0[i];
  }

  /// Displacement of the image of j minus that of i (small-strain kinematics).
  void relative_displacement(std::size_t b, double& dux, double& duy) const {
    const auto i = bi[b], j = bj[b];
    dux = (x[j] - x0[j]) - (x[i] - x0[i]) + img_x[b] * (a1x - box.lx()) + img_y[b] * a2x;
    duy = (y[j] - y0[j]) - (y[i] - y0[i]) + img_x[b] * a1y + img_y[b] * (a2y - box.ly());
  }

  // Periodic cell: image vectors a1 = (I + G)(Lx, 0), a2 = (I + G)(0, Ly)
  CellGradient cell;
  double a1x = 0, a1y = 0, a2x = 0, a2y = 0;
  void set_cell(const CellGradient& g);

  // Clock
  std::int64_t step = 0;
  double time = 0;
  double dt = 0;

  /// Branch vector of bond b in the current configuration.
  void branch(std::size_t b, double& dx, double& dy) const {
    const auto i = bi[b], j = bj[b];
    dx = x[j] - x[i] + img_x[b] * a1x + img_y[b] * a2x;
    dy = y[j] - y[i] + img_x[b] * a1y + img_y[b] * a2y;
  }
  /// Rest direction of bond b (reference configuration).
  void rest_direction(std::size_t b, double& nx, double& ny) const;
  /// Evaluates bond b in the current configuration (the physics of physics/bond_law.hpp).
  BondResponse evaluate_bond(std::size_t b) const;

  /// Full-step velocity of particle i at the current step (valid after forces are computed).
  double full_vx(std::size_t i) const { return vx[i] + 0.5 * dt * fx(i) * inv_mass[i]; }
  double full_vy(std::size_t i) const { return vy[i] + 0.5 * dt * fy(i) * inv_mass[i]; }
  double full_omega(std::size_t i) const {
    return omega[i] + 0.5 * dt * torque[i] * inv_inertia[i];
  }
};

}  // namespace ddem
