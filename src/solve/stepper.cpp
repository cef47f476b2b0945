#include "solve/stepper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "solve/strain_condensation.hpp"

namespace ddem {
namespace {

template <bool kSmall, bool kRotation, bool kStrain, bool kDamping>
class Kernel final : public Stepper {
 public:
  Kernel(System& s, const StepperOptions& o, const Features& f) : s_(s), opt_(o), features_(f) {
    if constexpr (kStrain)
      if (s_.strain_scheme == StrainScheme::equilibrated)
        condensation_ = std::make_unique<StrainCondensation>(s_);
  }

  std::string kernel() const override {
    std::string name = kRotation ? "translation+rotation" : "translation";
    if (kSmall) name = "small_strain:" + name;
    if (kStrain) name += "+strain";
    if (kDamping) name += "+local_damping";
    return name;
  }
  const Features& features() const override { return features_; }

  void compute_forces() override {
    if (opt_.cell_motion) s_.set_cell(opt_.cell_motion(s_.time));
    double* fx = s_.fx.data();
    double* fy = s_.fy.data();
    const std::size_t n = s_.n_particles();
    for (std::size_t i = 0; i < n; ++i) fx[i] = fy[i] = 0.0;
    if constexpr (kRotation)
      for (std::size_t i = 0; i < n; ++i) s_.torque[i] = 0.0;
    if constexpr (kStrain) std::fill(s_.tau.begin(), s_.tau.end(), 0.0);
    bond_forces();
  }

  void update_strains() override {
    if constexpr (kStrain) {
      if (condensation_) {
        condensation_->correct(s_);
        return;
      }
      double* e = s_.strain.data();
      double* tau = s_.tau.data();
      const Mat3* m = s_.strain_m.data();
      const Mat3* nn = s_.strain_n.data();
      for (std::size_t i = 0; i < s_.n_particles(); ++i) {
        double* ei = e + 3 * i;
        double* ti = tau + 3 * i;
        const Mat3& a = m[i];
        const Mat3& b = nn[i];
        const double e0 = a[0] * ti[0] + a[1] * ti[1] + a[2] * ti[2] + b[0] * ei[0] + b[1] * ei[1] + b[2] * ei[2];
        const double e1 = a[3] * ti[0] + a[4] * ti[1] + a[5] * ti[2] + b[3] * ei[0] + b[4] * ei[1] + b[5] * ei[2];
        const double e2 = a[6] * ti[0] + a[7] * ti[1] + a[8] * ti[2] + b[6] * ei[0] + b[7] * ei[1] + b[8] * ei[2];
        ei[0] = e0;
        ei[1] = e1;
        ei[2] = e2;
      }
    }
  }

  void advance(std::int64_t steps) override {
    for (std::int64_t k = 0; k < steps; ++k) {
      if (opt_.drive) opt_.drive(s_, s_.time + 0.5 * s_.dt);
      kick_drift();
      ++s_.step;
      s_.time = static_cast<double>(s_.step) * s_.dt;
      if (opt_.cell_motion) s_.set_cell(opt_.cell_motion(s_.time));
      bond_forces();
      if constexpr (kStrain) {
        if (condensation_) {
          // Balance the strains at x_{n+1}, then the forces of the balanced state: the step
          // integrates the condensed conservative system (solve/strain_condensation.hpp).
          condensation_->correct(s_);
          compute_forces();
        } else {
          update_strains();  // from the forces of the previous strains: lagged by a step
        }
      }
    }
  }

  double equilibrate() override {
    if constexpr (kStrain) {
      if (condensation_) {
        double change = 0;
        for (int sweep = 0; sweep < 200; ++sweep) {
          compute_forces();
          change = condensation_->correct(s_);
          double size = 0;
          for (const double e : s_.strain) size = std::max(size, std::abs(e));
          if (change <= 1e-14 * size) break;
        }
        return change;
      }
    }
    return -1;
  }

 private:
  static double damped(double f, double v, double alpha) {
    // Cundall local damping: a force of magnitude alpha |f| opposing the velocity.
    return f - alpha * std::abs(f) * ((v > 0) - (v < 0));
  }

  // v += dt f / m; x += dt v; then f = 0 ready for the bond loop (one pass over particles).
  void kick_drift() {
    const std::size_t n = s_.n_particles();
    const double dt = s_.dt;
    double* x = s_.x.data();
    double* y = s_.y.data();
    double* vx = s_.vx.data();
    double* vy = s_.vy.data();
    double* fx = s_.fx.data();
    double* fy = s_.fy.data();
    const double* im = s_.inv_mass.data();
    const double alpha = opt_.local_damping;
    for (std::size_t i = 0; i < n; ++i) {
      double gx = fx[i], gy = fy[i];
      if constexpr (kDamping) {
        gx = damped(gx, vx[i], alpha);
        gy = damped(gy, vy[i], alpha);
      }
      vx[i] += dt * gx * im[i];
      vy[i] += dt * gy * im[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      fx[i] = 0.0;
      fy[i] = 0.0;
    }
    if constexpr (kStrain) std::fill(s_.tau.begin(), s_.tau.end(), 0.0);
    if constexpr (kRotation) {
      double* th = s_.theta.data();
      double* om = s_.omega.data();
      double* tq = s_.torque.data();
      double* c = s_.cos_theta.data();
      double* sn = s_.sin_theta.data();
      const double* ii = s_.inv_inertia.data();
      for (std::size_t i = 0; i < n; ++i) {
        double g = tq[i];
        if constexpr (kDamping) g = damped(g, om[i], alpha);
        om[i] += dt * g * ii[i];
        th[i] += dt * om[i];
        if constexpr (!kSmall) {  // the finite law rotates the bond's rest direction
          c[i] = std::cos(th[i]);
          sn[i] = std::sin(th[i]);
        }
        tq[i] = 0.0;
      }
    }
  }

  // The bond loop. Every array is read through a local restrict pointer so that the compiler
  // need not reload the System's vectors after each scattered store.
  void bond_forces() {
    const std::size_t nb = s_.n_bonds();
    const std::int32_t* __restrict bi = s_.bi.data();
    const std::int32_t* __restrict bj = s_.bj.data();
    const std::int8_t* __restrict ix = s_.img_x.data();
    const std::int8_t* __restrict iy = s_.img_y.data();
    const double* __restrict r0 = s_.r0.data();
    const double* __restrict x = s_.x.data();
    const double* __restrict y = s_.y.data();
    double* __restrict fx = s_.fx.data();
    double* __restrict fy = s_.fy.data();
    const double a1x = s_.a1x, a1y = s_.a1y, a2x = s_.a2x, a2y = s_.a2y;
    const double kn = s_.kn, kt = s_.kt;
    [[maybe_unused]] const TangentialRest* __restrict rest = s_.rest.data();
    [[maybe_unused]] const double* __restrict ct = s_.cos_theta.data();
    [[maybe_unused]] const double* __restrict sn = s_.sin_theta.data();
    [[maybe_unused]] double* __restrict tq = s_.torque.data();
    [[maybe_unused]] const double* __restrict eps = s_.strain.data();
    [[maybe_unused]] double* __restrict tau = s_.tau.data();
    [[maybe_unused]] const double* __restrict rad = s_.r.data();
    [[maybe_unused]] const double* __restrict x0 = s_.x0.data();
    [[maybe_unused]] const double* __restrict y0 = s_.y0.data();
    [[maybe_unused]] const double* __restrict th = s_.theta.data();
    // Image displacement of the periodic cell: (I + G) L - L.
    [[maybe_unused]] const double g1x = a1x - s_.box.lx(), g2y = a2y - s_.box.ly();
    for (std::size_t b = 0; b < nb; ++b) {
      const std::int32_t i = bi[b], j = bj[b];
      EndStrains st;
      if constexpr (kStrain) st = EndStrains{eps + 3 * i, eps + 3 * j, rad[i], rad[j]};
      BondResponse f;
      if constexpr (kSmall) {
        const double dux = x[j] - x0[j] - x[i] + x0[i] + ix[b] * g1x + iy[b] * a2x;
        const double duy = y[j] - y0[j] - y[i] + y0[i] + ix[b] * a1y + iy[b] * g2y;
        if constexpr (kRotation) {
          f = bond_small_strain<true, kStrain>(dux, duy, kn, kt, rest[b], th[i], th[j], st);
          tq[i] += f.mi;
          tq[j] += f.mj;
        } else {
          f = bond_small_strain<false, kStrain>(dux, duy, kn, kt, rest[b], 0.0, 0.0, st);
        }
      } else {
        const double dx = x[j] - x[i] + ix[b] * a1x + iy[b] * a2x;
        const double dy = y[j] - y[i] + ix[b] * a1y + iy[b] * a2y;
        if constexpr (kRotation) {
          f = bond_tangential<kStrain>(dx, dy, r0[b], kn, kt, rest[b], ct[i], sn[i], ct[j], sn[j],
                                       st);
          tq[i] += f.mi;
          tq[j] += f.mj;
        } else {
          f = bond_normal<kStrain>(dx, dy, r0[b], kn, st);
        }
      }
      fx[i] += f.fx;
      fy[i] += f.fy;
      fx[j] -= f.fx;
      fy[j] -= f.fy;
      if constexpr (kStrain) {
        // Particle stress sums: both ends add r sym(n (x) f_i) (s_j = -r_j n, f_j = -f_i).
        add_stress(tau + 3 * i, st.ri, f.nx, f.ny, f.fx, f.fy);
        add_stress(tau + 3 * j, st.rj, f.nx, f.ny, f.fx, f.fy);
      }
    }
  }

  System& s_;
  StepperOptions opt_;
  Features features_;
  std::unique_ptr<StrainCondensation> condensation_;  ///< equilibrated scheme only
};

// Dispatch, once per stepper: one branch per compiled axis.
template <bool kSmall, bool kRotation, bool kStrain>
std::unique_ptr<Stepper> pick_damping(System& s, const StepperOptions& o, const Features& f) {
  if (f.local_damping) return std::make_unique<Kernel<kSmall, kRotation, kStrain, true>>(s, o, f);
  return std::make_unique<Kernel<kSmall, kRotation, kStrain, false>>(s, o, f);
}
template <bool kSmall, bool kRotation>
std::unique_ptr<Stepper> pick_strain(System& s, const StepperOptions& o, const Features& f) {
  if (f.strain) return pick_damping<kSmall, kRotation, true>(s, o, f);
  return pick_damping<kSmall, kRotation, false>(s, o, f);
}
template <bool kSmall>
std::unique_ptr<Stepper> pick_rotation(System& s, const StepperOptions& o, const Features& f) {
  if (f.rotation) return pick_strain<kSmall, true>(s, o, f);
  return pick_strain<kSmall, false>(s, o, f);
}

// Block-Jacobi sweeps with the configuration held: the strains of a static equilibrium.
void equilibrate_strains(System& s, Stepper& stepper) {
  const std::vector<Mat3> self = s.self_stiffness();
  std::vector<Mat3> m(s.n_particles()), n(s.n_particles());
  for (std::size_t i = 0; i < s.n_particles(); ++i)
    strain_update_matrices(StrainScheme::block_jacobi, s.compliance, self[i], s.particle_area(i),
                           0.0, m[i], n[i]);
  std::swap(m, s.strain_m);
  std::swap(n, s.strain_n);
  for (int sweep = 0; sweep < 10000; ++sweep) {
    const std::vector<double> before = s.strain;
    stepper.compute_forces();
    stepper.update_strains();
    double change = 0, size = 0;
    for (std::size_t k = 0; k < before.size(); ++k) {
      change = std::max(change, std::abs(s.strain[k] - before[k]));
      size = std::max(size, std::abs(s.strain[k]));
    }
    if (change <= 1e-14 * size) break;
  }
  std::swap(m, s.strain_m);
  std::swap(n, s.strain_n);
}

}  // namespace

Features required_features(const System& system, const StepperOptions& options) {
  Features f;
  f.small_strain = system.small_strain();
  f.rotation = system.has_rotation();
  f.strain = system.has_strain();
  f.local_damping = options.local_damping > 0;
  return f;
}

std::unique_ptr<Stepper> make_stepper(System& system, const StepperOptions& options) {
  return make_stepper(system, options, required_features(system, options));
}

std::unique_ptr<Stepper> make_stepper(System& system, const StepperOptions& options,
                                      const Features& features) {
  const Features need = required_features(system, options);
  if (features.small_strain != need.small_strain)
    throw std::logic_error("make_stepper: the kinematics kernel must match the system's");
  if ((need.rotation && !features.rotation) || (need.strain && !features.strain) ||
      (need.local_damping && !features.local_damping))
    throw std::logic_error("make_stepper: features lack what the system requires");
  if (features.rotation && !system.has_rotation())
    throw std::logic_error("make_stepper: rotation kernel needs rotation state (kt > 0)");
  if (features.strain && !system.has_strain())
    throw std::logic_error("make_stepper: strain kernel needs a ddem system");
  if (!(options.dt > 0)) throw std::logic_error("make_stepper: dt must be > 0");
  if (options.local_damping < 0 || options.local_damping >= 1)
    throw std::logic_error("make_stepper: local damping must be in [0, 1)");
  system.dt = options.dt;

  std::unique_ptr<Stepper> stepper = features.small_strain
                                         ? pick_rotation<true>(system, options, features)
                                         : pick_rotation<false>(system, options, features);
  if (features.strain && stepper->equilibrate() < 0) equilibrate_strains(system, *stepper);
  // Full-step velocities in, half-step velocities out: v_{-1/2} = v_0 - dt/2 f_0 / m.
  stepper->compute_forces();
  const double h = 0.5 * options.dt;
  for (std::size_t i = 0; i < system.n_particles(); ++i) {
    system.vx[i] -= h * system.fx[i] * system.inv_mass[i];
    system.vy[i] -= h * system.fy[i] * system.inv_mass[i];
  }
  if (system.has_rotation())
    for (std::size_t i = 0; i < system.n_particles(); ++i)
      system.omega[i] -= h * system.torque[i] * system.inv_inertia[i];
  return stepper;
}

}  // namespace ddem
