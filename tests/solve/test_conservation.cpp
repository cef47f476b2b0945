// Conservation in undamped runs: no secular energy drift on the seed scene, and linear and
// angular momentum of a free sample.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "approx.hpp"
#include "fixtures.hpp"
#include "experiment/initial_fields.hpp"
#include "io/sample_json.hpp"
#include "measure/energy.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
using test::seed_sample;
Material material(double a, Kinematics k = Kinematics::finite) { return test::dem_material(a, k); }
}  // namespace

TEST_CASE("seed pulse, undamped, 1e5 steps at 0.8 dt_cr: no secular energy drift", "[slow]") {
  // The seed's pulse shape (cosine, L = 10 mm, on the seed sample with its fixed right edge and
  // periodic y) at an amplitude of 1e-9 m, where the response is linear to ~1e-7: the drift
  // measured is then the scheme's own. (At the seed's 1e-5 m the geometric nonlinearity of the
  // bonds, strains ~6e-3, makes the leapfrog lose ~5e-4 of the energy per 1e5 steps at 0.8 dt_cr
  // -- a discretisation error that shrinks with dt; see the closing note of the foundation issue.)
  for (const double a : {0.0, 0.5}) {
    System s(seed_sample(), material(a));
    apply_initial_fields(s, {CosinePulse{Axis::y, 1e-9, 0.01, s.box.xlo}}, {});
    const CriticalStep cs = critical_time_step(s);
    auto stepper = make_stepper(s, StepperOptions{0.8 * cs.dt_cr, 0, {}});
    const int n = 100000, window = 1000;
    double first = 0, last = 0, full_first = 0, full_last = 0, lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < n; ++k) {
      const double e = leapfrog_invariant(s), full = energies(s).total();
      if (k < window) {
        first += e / window;
        full_first += full / window;
      }
      if (k >= n - window) {
        last += e / window;
        full_last += full / window;
      }
      lo = std::min(lo, full);
      hi = std::max(hi, full);
      stepper->advance(1);
    }
    const double drift = std::abs(last - first) / first;
    // Reported, not hidden: the full-step energy oscillates about the invariant by
    // dt^2/8 sum |f|^2/m, large here because a smooth field imposed on a random packing loads
    // its high-frequency (non-affine) modes; its 1e3-step means differ by what the coherent
    // start leaves in the first window.
    WARN("kt/kn = " << a << ": leapfrog energy drift " << drift << "; full-step energy: window "
                    << "means differ by " << std::abs(full_last - full_first) / full_first
                    << ", bounded oscillation (max - min) / E = " << (hi - lo) / full_first);
    // The forces derive from a potential and the scheme is symplectic: no secular drift; what
    // is left is round-off (~1e-16 per step, ~1e-13 after 1e5 steps) and the ~1e-7 residual
    // geometric nonlinearity at this amplitude.
    REQUIRE(drift < 1e-6);
    // The full-step energy stays within the leapfrog's bound: at most a factor
    // 1 / (1 - (omega dt / 2)^2) = 1 / (1 - 0.64) of the invariant for any mode.
    REQUIRE(hi <= first / (1 - 0.64));
    REQUIRE(lo >= first * (1 - 1e-6));
  }
}

TEST_CASE("seed pulse at the seed's amplitude, small-strain bonds: no secular energy drift", "[slow]") {
  // The seed's pulse itself (A = 1e-5 m, L = 10 mm) on the seed sample with geometrically linear
  // bonds: the system is exactly linear, so the leapfrog's discrete energy is an exact invariant.
  for (const double a : {0.0, 0.5}) {
    System s(seed_sample(), material(a, Kinematics::small_strain));
    apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.01, s.box.xlo}}, {});
    auto stepper = make_stepper(s, StepperOptions{0.8 * critical_time_step(s).dt_cr, 0, {}});
    REQUIRE(stepper->kernel().rfind("small_strain:", 0) == 0);
    const int n = 100000, window = 1000;
    double first = 0, last = 0, lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < n; ++k) {
      const double e = leapfrog_invariant(s), full = energies(s).total();
      if (k < window) first += e / window;
      if (k >= n - window) last += e / window;
      lo = std::min(lo, full);
      hi = std::max(hi, full);
      stepper->advance(1);
    }
    const double drift = std::abs(last - first) / first;
    WARN("small strain, kt/kn = " << a << ": leapfrog energy drift " << drift
                                  << "; full-step energy oscillation (max - min) / E = "
                                  << (hi - lo) / first);
    // Exactly linear and symplectic: round-off only (~1e-16 per step; ~1e-13 after 1e5 steps).
    REQUIRE(drift < 1e-6);
  }
}

TEST_CASE("small-strain and finite bonds agree at small amplitude") {
  for (const double a : {0.0, 0.5}) {
    System fin(seed_sample(), material(a)), lin(seed_sample(), material(a, Kinematics::small_strain));
    for (System* s : {&fin, &lin})
      apply_initial_fields(*s, {CosinePulse{Axis::y, 1e-9, 0.01, s->box.xlo}}, {});
    const double dt = 0.8 * critical_time_step(fin).dt_cr;
    auto sf = make_stepper(fin, StepperOptions{dt, 0, {}});
    auto sl = make_stepper(lin, StepperOptions{dt, 0, {}});
    sf->advance(250);
    sl->advance(250);
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < fin.n_particles(); ++i) {
      worst = std::max({worst, std::abs(fin.x[i] - lin.x[i]), std::abs(fin.y[i] - lin.y[i])});
      scale = std::max(scale, std::abs(fin.y[i] - fin.y0[i]));
    }
    // They differ by the geometric nonlinearity, O(strain) ~ 2 pi A / L ~ 6e-7 relative, plus
    // position round-off (~1e-16 x 1.6e-2 m / 1e-9 m ~ 2e-9 relative); allow 1e-5.
    INFO("kt/kn = " << a << ": max difference / max displacement = " << worst / scale);
    REQUIRE(worst / scale < 1e-5);
  }
}

TEST_CASE("seed pulse at the seed's amplitude: the energy error is a discretisation error", "[slow]") {
  // At A = 1e-5 m the bonds' geometric nonlinearity (strains ~6e-3) couples the modes, and the
  // leapfrog at 0.8 dt_cr then loses energy slowly (measured ~5e-4 per 1e5 steps). A force that
  // did not derive from the bond potential would drift at a rate independent of dt; this drift
  // must vanish with dt at least like dt^2 (the scheme's order): halving dt over the same
  // 1e5 steps must cut it by more than 4.
  auto drift = [](double factor) {
    System s(seed_sample(), material(0.0));
    apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.01, s.box.xlo}}, {});
    auto stepper = make_stepper(s, StepperOptions{factor * critical_time_step(s).dt_cr, 0, {}});
    const int n = 100000, window = 1000;
    double first = 0, last = 0;
    for (int k = 0; k < window; ++k, stepper->advance(1)) first += energies(s).total() / window;
    stepper->advance(n - 2 * window);
    for (int k = 0; k < window; ++k, stepper->advance(1)) last += energies(s).total() / window;
    return std::abs(last - first) / first;
  };
  const double d08 = drift(0.8), d04 = drift(0.4);
  WARN("seed amplitude, 1e5 steps: energy drift " << d08 << " at 0.8 dt_cr, " << d04
                                                  << " at 0.4 dt_cr");
  REQUIRE(d04 < d08 / 4);
}

TEST_CASE("free sample: linear and angular momentum are conserved") {
  // The seed sample cut free: no periodic bonds, no fixed particles.
  const Sample free = test::cut_free(seed_sample());
  for (const double a : {0.0, 0.5}) {
    System s(free, material(a));
    // Random velocities with a net drift and spin, plus the seed pulse.
    apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.01, s.box.xlo}},
                         {RandomField{0.5, 11}, UniformField{0.3, -0.2}});
    if (s.has_rotation())
      for (std::size_t i = 0; i < s.n_particles(); ++i) s.omega[i] = 1e3 * std::sin(double(i));
    const CriticalStep cs = critical_time_step(s);
    auto stepper = make_stepper(s, StepperOptions{0.8 * cs.dt_cr, 0, {}});
    const Momentum m0 = momentum(s);
    double pscale = 0, lscale = 0;
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      pscale += s.mass[i] * std::hypot(s.full_vx(i), s.full_vy(i));
      lscale += s.mass[i] * std::hypot(s.full_vx(i), s.full_vy(i)) * std::hypot(s.x[i], s.y[i]);
    }
    stepper->advance(20000);
    const Momentum m1 = momentum(s);
    // Every bond force pair is equal and opposite and its moments balance the couple of the
    // pair (the potential is invariant under rigid motion), and the leapfrog conserves
    // sum x_n x p_n exactly: only round-off remains, ~1e-16 per force sum over 2e4 steps
    // (random walk ~1e-14 of the momentum scale); allow 1e-11.
    INFO("kt/kn = " << a);
    REQUIRE(std::abs(m1.px - m0.px) < 1e-11 * pscale);
    REQUIRE(std::abs(m1.py - m0.py) < 1e-11 * pscale);
    REQUIRE(std::abs(m1.lz - m0.lz) < 1e-11 * lscale);
  }
}
