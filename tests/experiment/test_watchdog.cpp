// The guards of every explicit run: the watchdog (experiment/watchdog.hpp: a non-finite state
// and a grown leapfrog invariant are numerical failures whose message names the step, the
// particle, the quantity and what to change), the conservation verdict, and the bound on the
// recorded histories (experiment/scene.hpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "experiment/scene.hpp"
#include "experiment/watchdog.hpp"
#include "fixtures.hpp"
#include "measure/energy.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
// The failure message of `s` after its velocities are scaled by `scale` (empty: no failure).
std::string failure_after(System& s, double scale) {
  s.dt = 0.5 * critical_time_step(s).dt_cr;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    s.y[i] += 1e-8 * std::sin(1.0 + 3.7 * static_cast<double>(i));
    s.vx[i] = std::cos(2.0 + 1.3 * static_cast<double>(i));
  }
  make_stepper(s, StepperOptions{s.dt})->compute_forces();
  const Energies e = energies(s);
  REQUIRE(98 * e.kinetic > e.total() - e.kinetic);  // so that x10 exceeds 2x (see below)
  const Watchdog dog(s, /*driven=*/false, s.dt / 0.5);
  dog.check(s);  // the state it started from passes
  for (auto& v : s.vx) v *= scale;
  try {
    dog.check(s);
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("watchdog: energy growth is a numerical failure that names its remedy") {
  // Velocities x1.1 keep the invariant below 2x its start (kinetic energy x1.21); x10 multiply
  // the kinetic part K by 100, above 2x the start when 98 K exceeds the potential part (checked:
  // velocities ~1 m/s against displacements of 1e-8 m).
  {
    System s(test::hex_cell(6), test::dem_material(0.5));
    REQUIRE(failure_after(s, 1.1).empty());
  }
  System dem(test::hex_cell(6), test::dem_material(0.5));
  const std::string m = failure_after(dem, 10);
  CHECK(m.find("energy grows without a source") != std::string::npos);
  CHECK(m.find("lower the step (time.safety or time.dt)") != std::string::npos);

  // A lagged strain scheme under finite kinematics: its finite-amplitude limit is not the step's.
  System lagged(test::hex_cell(6), test::ddem_material(0.5, 5, 0.3, Plane::plane_strain,
                                                       StrainScheme::block_jacobi));
  const std::string l = failure_after(lagged, 10);
  CHECK(l.find("use material.strain_scheme \"equilibrated\"") != std::string::npos);

  System balanced(test::hex_cell(6), test::ddem_material(0.5, 5, 0.3, Plane::plane_strain,
                                                         StrainScheme::equilibrated));
  const std::string b = failure_after(balanced, 10);
  CHECK(b.find("lower the step") != std::string::npos);
  CHECK(b.find("equilibrated") == std::string::npos);
}

TEST_CASE("watchdog: a non-finite state names the particle and the field") {
  System s(test::hex_cell(4), test::dem_material(0.5));
  s.dt = 0.5 * critical_time_step(s).dt_cr;
  make_stepper(s, StepperOptions{s.dt})->compute_forces();
  const Watchdog dog(s, /*driven=*/true, s.dt / 0.5);
  s.vy[5] = std::nan("");
  try {
    dog.check(s);
    FAIL("a NaN velocity passed the watchdog");
  } catch (const NumericalError& e) {
    CHECK(std::string(e.what()).find("particle 5: vy = nan") != std::string::npos);
  }
}

TEST_CASE("a run says whether its leapfrog invariant is conserved, and why not") {
  // Undamped, undriven DEM or equilibrated DDEM conserve it; local damping and the lagged DDEM
  // strains remove energy; a boundary pulse feeds it in.
  const auto reason = [](Material m, double damping, bool driven) {
    Scene s;
    s.sample = test::hex_cell(4, HexPeriodicity::y_only);
    s.material = m;
    s.local_damping = damping;
    if (driven) s.velocity_pulse = VelocityPulse{Edge::left, Axis::y, 1e-3, 1e-7};
    s.initial_velocity = {CosinePulse{Axis::y, 1e-3, 1e-3, s.sample.box.xlo}};
    s.steps = 20;
    s.energy_every = 10;
    PreparedScene p = prepare_scene(std::move(s));
    const SceneResult r = run_scene(p);
    REQUIRE(r.final_invariant);
    return r.invariant_not_conserved;
  };
  const auto ddem = [](StrainScheme scheme) {
    return test::ddem_material(0.5, 5, 0.3, Plane::plane_strain, scheme);
  };
  CHECK(reason(test::dem_material(0.5), 0, false).empty());
  CHECK(reason(ddem(StrainScheme::equilibrated), 0, false).empty());
  CHECK(reason(ddem(StrainScheme::block_jacobi), 0, false).find("lagged DDEM strains") !=
        std::string::npos);
  CHECK(reason(test::dem_material(0.5), 0.1, false).find("local damping") != std::string::npos);
  CHECK(reason(test::dem_material(0.5), 0, true).find("driven") != std::string::npos);
}

TEST_CASE("recorded histories are bounded: an automatic probe cadence fits its budget") {
  // 400 discs probed, 5 quantities (kt > 0): 16 000 bytes per sample. 20 000 steps at every
  // step would take 320 MB > kAutoHistoryBytes (268 MB): the smallest cadence that fits is 2.
  Scene s;
  s.sample = test::hex_cell(20);
  s.material = test::dem_material(0.5);
  for (std::int32_t p = 0; p < 400; ++p) s.probes.push_back(Probe{p, {}});
  s.steps = 20000;
  s.probe_every = 0;
  CHECK(prepare_scene(s).scene.probe_every == 2);
  s.steps = 1000;  // 16 MB: every step
  CHECK(prepare_scene(s).scene.probe_every == 1);
  // An explicit cadence beyond kMaxHistoryBytes is refused before the run.
  s.steps = 1000000;  // 16 GB
  s.probe_every = 1;
  CHECK_THROWS_WITH(prepare_scene(s), Catch::Contains("/probes/every") && Catch::Contains("sample less often"));
}

TEST_CASE("prepare_scene validates a library caller's material, one line per problem") {
  // The scene files are validated by io; a Scene built in C++ goes through the same rules
  // (physics/material.cpp: material_problems) before anything is built from it.
  Scene s;
  s.sample = test::hex_cell(4);
  s.material = test::ddem_material(0.5, 5, 0.3, Plane::plane_strain, StrainScheme::block_jacobi);
  s.steps = 10;
  s.material.kn = -1;
  s.material.rho_p = std::nan("");
  s.material.nu_p = 0.7;
  try {
    prepare_scene(s);
    FAIL("accepted a negative kn");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Catch::Contains("/material/kn = -1") && Catch::Contains("/material/rho_p") &&
                         Catch::Contains("/material/nu_p = 0.7"));
  }
}
