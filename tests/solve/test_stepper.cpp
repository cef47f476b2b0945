// Dispatch: what a scene needs picks one compiled kernel (design.md §7).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "approx.hpp"
#include "experiment/initial_fields.hpp"
#include "sample/random_packing.hpp"
#include "sample/sample_spec.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
// A straight chain along x, periodic in x: a longitudinal pulse never shears a bond.
Sample chain(int n, double r) {
  Sample s;
  s.box = Box{0, 2 * r * n, -r, r, true, false};
  for (int k = 0; k < n; ++k) {
    s.x.push_back(r + 2 * r * k);
    s.y.push_back(0);
    s.r.push_back(r);
  }
  for (int k = 0; k + 1 < n; ++k) s.bonds.push_back(Bond{k, k + 1, 0, 0, 2 * r});
  s.bonds.push_back(Bond{0, n - 1, -1, 0, 2 * r});
  return s;
}
}  // namespace

TEST_CASE("kt = 0 and kt > 0 take different kernels and agree where they must") {
  const double r = 1e-4;
  Material m;
  m.kn = 1e10;
  m.rho_p = 2000;
  System plain(chain(200, r), m);
  m.kt = 0.5 * m.kn;
  System rotating(chain(200, r), m);
  REQUIRE_FALSE(plain.has_rotation());
  REQUIRE(rotating.has_rotation());
  REQUIRE(plain.bytes_per_particle() < rotating.bytes_per_particle());

  const CosinePulse pulse{Axis::x, 1e-3 * r, 60 * r, 0.0};
  apply_initial_fields(plain, {pulse}, {});
  apply_initial_fields(rotating, {pulse}, {});
  const double dt = 0.8 * critical_time_step(plain).dt_cr;
  auto a = make_stepper(plain, StepperOptions{dt, 0, {}});
  auto b = make_stepper(rotating, StepperOptions{dt, 0, {}});
  REQUIRE(a->kernel() == "translation");
  REQUIRE(b->kernel() == "translation+rotation");
  a->advance(3000);
  b->advance(3000);
  // Along the chain t = (0, +-1) and every rotation stays exactly 0, so the tangential terms
  // are exact zeros and the translational trajectories must be identical to the last bit.
  REQUIRE(plain.x == rotating.x);
  REQUIRE(plain.y == rotating.y);
  REQUIRE(plain.vx == rotating.vx);
  // ... and the pulse did travel.
  double moved = 0;
  for (std::size_t i = 0; i < plain.n_particles(); ++i)
    moved = std::max(moved, std::abs(plain.x[i] - plain.x0[i]));
  REQUIRE(moved > 1e-4 * r);
}

TEST_CASE("requested features must cover what the system needs") {
  Material m;
  m.kn = 1e10;
  m.kt = 1e9;
  m.rho_p = 2000;
  System s(chain(10, 1e-4), m);
  REQUIRE_THROWS_AS(make_stepper(s, StepperOptions{1e-9, 0, {}}, Features{false, false}),
                    std::logic_error);
  REQUIRE(make_stepper(s, StepperOptions{1e-9, 0.5, {}})->kernel() ==
          "translation+rotation+local_damping");
}

TEST_CASE("two and three threads give bit-identical histories to one thread") {
  // Every compiled kernel but the equilibrated scheme's (serial by design), on a random
  // periodic packing with a shear and a longitudinal pulse, so that every bond is stretched,
  // sheared and rotated; plus local damping, a moving cell and a drive on one combination.
  // The threads split the particles into blocks, one per thread at this size, so that many
  // bonds cross from one block to another (the periodic ones from the last to the first).
  // Last, bonds in an order System accepts but a checked sample does not have (reversed, each
  // written j -> i): the threads then fall back to one block.
  const RandomPackingParams rp = periodic_cell(1.003e-4, 1.449e-4, 0.1013, 400, 7);
  const Sample sample = make_random_packing(rp);
  Sample reordered = sample;
  std::reverse(reordered.bonds.begin(), reordered.bonds.end());
  for (Bond& b : reordered.bonds) {
    std::swap(b.i, b.j);
    b.img_x = static_cast<std::int8_t>(-b.img_x);
    b.img_y = static_cast<std::int8_t>(-b.img_y);
  }
  struct Combination {
    Kinematics kinematics;
    double kt_over_kn;
    bool ddem;
    bool damped_moving_cell;
    bool reordered = false;
  };
  std::vector<Combination> combinations;
  for (const Kinematics kin : {Kinematics::finite, Kinematics::small_strain})
    for (const double a : {0.0, 0.5})
      for (const bool ddem : {false, true}) combinations.push_back({kin, a, ddem, false});
  combinations.push_back({Kinematics::finite, 0.5, true, true});
  combinations.push_back({Kinematics::finite, 0.5, true, false, true});
  combinations.push_back({Kinematics::small_strain, 0.5, true, false, true});
  for (const Combination& c : combinations) {
    Material m;
    m.kn = 1e10;
    m.kt = c.kt_over_kn * m.kn;
    m.rho_p = 2000;
    m.kinematics = c.kinematics;
    if (c.ddem) {
      m.model = Model::ddem;
      m.ep = m.kn;
      m.nu_p = 0.3;
    }
    auto run = [&](int threads) {
      auto s = std::make_unique<System>(c.reordered ? reordered : sample, m);
      const double lx = s->box.lx();
      apply_initial_fields(*s,
                           {CosinePulse{Axis::y, 1e-3 * rp.rmin, 0.6 * lx, s->box.xlo},
                            CosinePulse{Axis::x, 5e-4 * rp.rmin, 0.4 * lx, s->box.xlo}},
                           {});
      StepperOptions o{0.5 * 2 / std::sqrt(omega_max_squared_bound(*s)), 0, {}};
      if (c.damped_moving_cell) {
        o.local_damping = 0.3;
        o.cell_motion = [](double t) { return CellGradient{1e3 * t, 0, 0, -5e2 * t}; };
        o.drive = [](System& sys, double t) { sys.vy[0] = 1e3 * t; };  // the drive's own path
      }
      o.threads = threads;
      auto stepper = make_stepper(*s, o);
      for (int chunk = 0; chunk < 4; ++chunk) stepper->advance(150);
      return s;
    };
    const auto one = run(1);
    INFO(to_string(c.kinematics) << " kt/kn " << c.kt_over_kn << (c.ddem ? " ddem" : " dem")
                                 << (c.damped_moving_cell ? " damped, moving cell, drive" : "")
                                 << (c.reordered ? " reordered bonds" : ""));
    for (const int threads : {2, 3}) {
      const auto many = run(threads);
      REQUIRE(many->step == one->step);
      REQUIRE(many->x == one->x);
      REQUIRE(many->y == one->y);
      REQUIRE(many->vx == one->vx);
      REQUIRE(many->vy == one->vy);
      REQUIRE(many->f == one->f);
      REQUIRE(many->theta == one->theta);
      REQUIRE(many->omega == one->omega);
      REQUIRE(many->torque == one->torque);
      REQUIRE(many->cos_theta == one->cos_theta);
      REQUIRE(many->strain == one->strain);
      REQUIRE(many->tau == one->tau);
    }
    double moved = 0;
    for (std::size_t i = 0; i < one->n_particles(); ++i)
      moved = std::max(moved, std::abs(one->y[i] - one->y0[i]));
    REQUIRE(moved > 1e-4 * rp.rmin);
  }
}

TEST_CASE("DDEM kernels: forces, moments and stress sums are System::evaluate_bond's") {
  // The kernels feed the bond law their own copy of r e per particle and sum the bonds' dyads
  // before the factor r; System::evaluate_bond takes the strains and radii as they are. After
  // steps that changed the strains (block_jacobi updates them after every bond pass, so the
  // kernel's copy is stale until the next pass derives it again) and a strain set from outside
  // (as a probe's rescaling does), compute_forces() must give the forces, moments and
  // tau = sum r sym(n (x) c) of the bonds of the current state. Tolerance: the two sums differ
  // in the order of their products (r once per particle against once per bond end), a few ulps
  // of the largest term; 1e-12 of it is 4500 ulps, and a stale or unscaled sum is off by order 1.
  const Sample sample = make_random_packing(periodic_cell(1.003e-4, 1.449e-4, 0.1013, 400, 7));
  for (const Kinematics kin : {Kinematics::finite, Kinematics::small_strain})
    for (const double a : {0.0, 0.5}) {
      Material m;
      m.kn = 1e10;
      m.kt = a * m.kn;
      m.rho_p = 2000;
      m.kinematics = kin;
      m.model = Model::ddem;
      m.ep = m.kn;
      m.nu_p = 0.3;
      System s(sample, m);
      apply_initial_fields(s, {CosinePulse{Axis::y, 1e-3 * 1.003e-4, 0.6 * s.box.lx(), s.box.xlo}}, {});
      auto stepper = make_stepper(s, StepperOptions{0.5 * 2 / std::sqrt(omega_max_squared_bound(s)), 0, {}});
      stepper->advance(40);
      for (const bool rescaled : {false, true}) {
        if (rescaled)
          for (double& e : s.strain) e *= 1.5;
        stepper->compute_forces();
        const std::size_t n = s.n_particles();
        std::vector<double> f(2 * n, 0.0), tq(n, 0.0), tau(3 * n, 0.0);
        double fmax = 0, tmax = 0, emax = 0;
        for (std::size_t b = 0; b < s.n_bonds(); ++b) {
          const BondResponse r = s.evaluate_bond(b);
          const auto i = static_cast<std::size_t>(s.bi[b]), j = static_cast<std::size_t>(s.bj[b]);
          f[2 * i] += r.fx;
          f[2 * i + 1] += r.fy;
          f[2 * j] -= r.fx;
          f[2 * j + 1] -= r.fy;
          tq[i] += r.mi;
          tq[j] += r.mj;
          for (std::size_t k = 0; k < 3; ++k) {
            tau[3 * i + k] += s.r[i] * r.dyad[k];
            tau[3 * j + k] += s.r[j] * r.dyad[k];
            tmax = std::max({tmax, std::abs(s.r[i] * r.dyad[k]), std::abs(s.r[j] * r.dyad[k])});
          }
          fmax = std::max(fmax, std::hypot(r.fx, r.fy));
        }
        for (double e : s.strain) emax = std::max(emax, std::abs(e));
        double df = 0, dm = 0, dt = 0;
        for (std::size_t i = 0; i < n; ++i) {
          df = std::max({df, std::abs(s.f[2 * i] - f[2 * i]), std::abs(s.f[2 * i + 1] - f[2 * i + 1])});
          dm = std::max(dm, std::abs(s.torque.empty() ? 0.0 : s.torque[i] - tq[i]));
          for (std::size_t k = 0; k < 3; ++k) dt = std::max(dt, std::abs(s.tau[3 * i + k] - tau[3 * i + k]));
        }
        INFO(to_string(kin) << " kt/kn " << a << (rescaled ? ", strains rescaled" : "") << ": |df| " << df
                            << " of " << fmax << ", |dM| " << dm << ", |dtau| " << dt << " of " << tmax);
        REQUIRE(emax > 1e-9);  // the strains are not zero, so the strain terms are tested
        REQUIRE(df <= 1e-12 * fmax);
        REQUIRE(dm <= 1e-12 * fmax * 1.449e-4);
        REQUIRE(dt <= 1e-12 * tmax);
      }
    }
}
