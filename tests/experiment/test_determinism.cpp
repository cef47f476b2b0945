// Same inputs, same outputs bit for bit (issue: reliability, determinism): the seed scene's run
// and a random packing with its elastic constants, each computed twice in one process and once
// more on another thread.
#include <catch2/catch.hpp>
#include <cstring>
#include <thread>

#include "experiment/elastic_constants.hpp"
#include "experiment/scene.hpp"
#include "fixtures.hpp"
#include "sample/sample_spec.hpp"

using namespace ddem;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The seed strip with its fixed right edge, the paper's shear pulse and 22 probes.
Scene seed_scene(std::int64_t steps) {
  Scene s;
  s.sample = test::seed_sample();
  s.material = test::dem_material(0.5);
  s.fixed_edges = {Edge::right};
  s.edge_tolerance = 0.05 * 1.003e-4;
  s.initial_displacement = {CosinePulse{Axis::y, 1e-5, 0.01, s.sample.box.xlo}};
  s.steps = steps;
  for (std::int32_t p = 0; p < 682; p += 31) s.probes.push_back(Probe{p, {}});
  return s;
}

SceneResult seed_run() {
  Scene s = seed_scene(300);
  s.energy_every = 50;
  PreparedScene prepared = prepare_scene(std::move(s));
  return run_scene(prepared);
}

}  // namespace

TEST_CASE("determinism: the seed scene runs bit for bit the same, on any thread") {
  const SceneResult a = seed_run(), b = seed_run();
  SceneResult c;
  std::thread([&] { c = seed_run(); }).join();
  for (const SceneResult* r : {&b, static_cast<const SceneResult*>(&c)}) {
    CHECK(r->steps == a.steps);
    CHECK(std::memcmp(&r->dt, &a.dt, sizeof a.dt) == 0);
    CHECK(same_bits(r->probes.values, a.probes.values));
    REQUIRE(r->energy.size() == a.energy.size());
    for (std::size_t k = 0; k < a.energy.size(); ++k)
      CHECK(std::memcmp(&r->energy[k].energies, &a.energy[k].energies, sizeof(Energies)) == 0);
  }
  CHECK(a.probes.values.size() > 1000);  // the comparison compared something
}

TEST_CASE("determinism: a random packing and its elastic constants, bit for bit") {
  const SampleSpec spec{periodic_cell(1.003e-4, 1.449e-4, 0.12, 800, 42), 1, 1};
  const Sample a = make_sample(spec), b = make_sample(spec);
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.y, b.y));
  CHECK(same_bits(a.r, b.r));
  REQUIRE(a.bonds.size() == b.bonds.size());
  for (std::size_t k = 0; k < a.bonds.size(); ++k) {
    CHECK(a.bonds[k].i == b.bonds[k].i);
    CHECK(a.bonds[k].j == b.bonds[k].j);
    CHECK(std::memcmp(&a.bonds[k].r0, &b.bonds[k].r0, sizeof(double)) == 0);
  }
  const Material m = test::dem_material(0.3);
  const ElasticConstants ea = elastic_constants(a, m), eb = elastic_constants(b, m);
  const double va[4] = {ea.homogenised.c11, ea.homogenised.c22, ea.homogenised.c12, ea.homogenised.c66};
  const double vb[4] = {eb.homogenised.c11, eb.homogenised.c22, eb.homogenised.c12, eb.homogenised.c66};
  CHECK(std::memcmp(va, vb, sizeof va) == 0);
}

TEST_CASE("determinism: a scene prepared with a System built beforehand runs as with its own") {
  // The wave test builds its System first (for the predictions) and hands it to prepare_scene,
  // which must hold the fixed edge in it as it does in its own build.
  const Scene s = seed_scene(200);
  auto given = std::make_unique<System>(s.sample, s.material);
  PreparedScene own = prepare_scene(s), with = prepare_scene(s, std::move(given));
  REQUIRE(own.scene.sample.fixed.size() > 0);
  for (const auto f : own.scene.sample.fixed) CHECK(with.system->inv_mass[static_cast<std::size_t>(f)] == 0.0);
  const SceneResult a = run_scene(own), b = run_scene(with);
  REQUIRE(a.probes.values.size() > 0);
  CHECK(same_bits(a.probes.values, b.probes.values));
}
