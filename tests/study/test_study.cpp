// The study layer (study/): expansion and keys, the runner (job-count independence, failures),
// tables over realisations, closed forms at every point, scale invariance.
#include <catch2/catch.hpp>
#include <cmath>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "approx.hpp"
#include "core/error.hpp"
#include "physics/ddem.hpp"
#include "study/runner.hpp"
#include "study/table.hpp"

using namespace ddem;

namespace {

StudySpec small_cells() {
  StudySpec s;
  s.experiment = ExperimentKind::elastic;
  s.sample.kind = SampleTemplate::Kind::random_cell;
  s.sample.n_particles = 200;
  s.axes = {{"kt_over_kn", {0.2, 0.5}}, {"porosity", {0.1, 0.12}}};
  s.realisations = 2;
  return s;
}

StudySpec hex_study() {
  StudySpec s;
  s.experiment = ExperimentKind::elastic;
  s.sample.kind = SampleTemplate::Kind::fixed;
  HexLatticeParams h;
  h.radius = 1e-4;
  h.nx = h.ny = 8;
  s.sample.fixed.source = h;
  s.axes = {{"kt_over_kn", {0.0, 0.25, 0.5, 1.0}}};
  return s;
}

double value(const Table& t, const AggregateRow& r, const std::string& column) {
  const int c = t.column(column);
  REQUIRE(c >= 0);
  return r.mean[static_cast<std::size_t>(c)];
}

std::vector<PointRow> run_all(const std::vector<Point>& pts, unsigned jobs) {
  RunnerOptions o;
  o.jobs = jobs;
  return run_points_in_memory(pts, o);
}

}  // namespace

TEST_CASE("study: expansion order, realisations fastest, stable distinct keys") {
  const StudySpec s = small_cells();
  const auto pts = expand(s);
  REQUIRE(pts.size() == 8);
  // porosity before kt_over_kn in canonical order (the first axis varies slowest).
  CHECK(std::get<double>(pts[0].coords[0].value) == 0.1);
  CHECK(pts[0].coords[0].axis == "porosity");
  CHECK(pts[0].coords[1].axis == "kt_over_kn");
  CHECK(pts[0].coords[2].axis == "realisation");
  CHECK(pts[1].realisation == 1);
  CHECK(std::get<double>(pts[2].coords[1].value) == 0.5);
  std::set<std::string> keys;
  for (const auto& p : pts) keys.insert(point_key(p));
  CHECK(keys.size() == pts.size());
  // Keys depend on the point only, not on the order of expansion.
  CHECK(point_key(expand(s)[5]) == point_key(pts[5]));
  // The micro parameters go through to_material: kt = kt_over_kn kn.
  CHECK(pts[2].material.kt == 0.5 * s.kn);
  // Realisations share the sample only within a realisation: 4 packings. Work units cover every
  // point once; a small study is cut into single points (a 64th of it), each unit one sample.
  std::set<std::string> samples;
  std::size_t covered = 0;
  for (const auto& u : work_units(pts)) {
    for (const std::size_t k : u) CHECK(canonical(pts[k].sample) == canonical(pts[u.front()].sample));
    covered += u.size();
    samples.insert(canonical(pts[u.front()].sample));
  }
  CHECK(covered == pts.size());
  CHECK(samples.size() == 4);
  // The first units are of four different samples: two threads build two packings at once.
  const auto units = work_units(pts);
  std::set<std::string> first;
  for (std::size_t u = 0; u < 4; ++u) first.insert(canonical(pts[units[u].front()].sample));
  CHECK(first.size() == 4);
}

TEST_CASE("study: invalid axes and combinations are one line each") {
  StudySpec s = small_cells();
  s.axes.push_back({"nu_p", {0.7}});
  s.axes.push_back({"bogus", {1.0}});
  s.axes.push_back({"kn_over_ep", {-1.0}});
  try {
    expand(s);
    FAIL("no error");
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 3);
    CHECK(e.lines()[0] == "/axes/nu_p/0 = 0.7: must be in [0, 0.5]");
    CHECK(e.lines()[1] == "/axes/bogus: unknown axis");
    CHECK(e.lines()[2] == "/axes/kn_over_ep/0 = -1: must be in [0, 1e+09] (0: rigid particles, DEM)");
  }
  StudySpec h = hex_study();
  h.axes.push_back({"porosity", {0.1}});
  h.realisations = 3;
  CHECK_THROWS_WITH(expand(h), Catch::Contains("/axes/porosity: needs a generated (random) sample"));
  // More than kMaxStudyPoints points: refused before they are built (1e12 would take the memory).
  StudySpec big = small_cells();
  big.axes = {{"kt_over_kn", std::vector<AxisValue>(1000, 0.5)}, {"porosity", std::vector<AxisValue>(1000, 0.1)}};
  big.realisations = 2;
  try {
    expand(big);
    FAIL("no error");
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 1);
    CHECK(e.lines()[0] == "1000 porosity x 1000 kt_over_kn x 2 realisations = 2e+06 points: at most 1e+06 in one study; split it");
  }
}

TEST_CASE("study: results do not depend on the job count") {
  const auto pts = expand(small_cells());
  const auto one = run_all(pts, 1), two = run_all(pts, 2);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    REQUIRE(one[k].ok);
    REQUIRE(two[k].ok);
    CHECK(one[k].values == two[k].values);  // bit for bit
  }
}

TEST_CASE("study: progress comes at every heartbeat while a long point runs, then per point") {
  StudySpec s = small_cells();
  s.sample.n_particles = 5000;  // its packing alone takes ~0.3 s
  s.axes = {{"kt_over_kn", {0.5}}};
  s.realisations = 1;
  const auto pts = expand(s);
  struct Discard final : PointSink {
    void record(const Point&, const std::string&, const PointOutcome&) override {}
  } sink;
  RunnerOptions o;
  o.jobs = 1;
  o.heartbeat = std::chrono::milliseconds(20);
  std::vector<Progress> seen;
  const RunnerReport rep = run_points(pts, {}, sink, o, [&](const Progress& p) { seen.push_back(p); });
  REQUIRE(rep.run == 1);
  REQUIRE(seen.size() >= 3);  // heartbeats while the point ran, then its end
  for (std::size_t k = 0; k + 1 < seen.size(); ++k) {
    CHECK(seen[k].done == 0);
    CHECK(seen[k].total == 1);
    if (k > 0) CHECK(seen[k].elapsed > seen[k - 1].elapsed);
  }
  CHECK(seen.back().done == 1);
}

TEST_CASE("study: a failing point is recorded with its reason, the others complete") {
  StudySpec s = small_cells();
  s.axes = {{"n_particles", {2.0, 200.0}}, {"kt_over_kn", {0.5}}};
  s.realisations = 1;
  const auto pts = expand(s);
  const auto rows = run_all(pts, 2);
  REQUIRE(rows.size() == 2);
  CHECK_FALSE(rows[0].ok);
  CHECK_THAT(rows[0].reason, Catch::StartsWith("rejected input: sample/random/"));
  CHECK(rows[1].ok);
  const Table t = make_table(s, pts, rows);
  CHECK(t.failed_points() == 1);
  CHECK(t.rows[0].n_failed == 1);
  CHECK(std::isnan(t.rows[0].mean[0]));
  CHECK(t.rows[1].n_ok == 1);
}

TEST_CASE("study: realisation statistics: mean, sample standard deviation, standard error") {
  const StudySpec s = small_cells();
  const auto pts = expand(s);
  const auto rows = run_all(pts, 2);
  const Table t = make_table(s, pts, rows);
  REQUIRE(t.rows.size() == 4);
  const int c = t.column("phi_E_plane_strain");
  const double a = rows[0].values[static_cast<std::size_t>(c)], b = rows[1].values[static_cast<std::size_t>(c)];
  CHECK(t.rows[0].mean[static_cast<std::size_t>(c)] == Approx((a + b) / 2).epsilon(1e-15));
  CHECK(t.rows[0].sd[static_cast<std::size_t>(c)] == Approx(std::abs(a - b) / std::sqrt(2.0)).epsilon(1e-12));
  CHECK(t.rows[0].se[static_cast<std::size_t>(c)] == Approx(std::abs(a - b) / 2).epsilon(1e-12));
}

TEST_CASE("study: hexagonal lattice study matches the closed forms at every point") {
  // design.md §4, plane-stress reading: E/kn = 2 sqrt(3)(1 + a)/(3 + a), nu = (1 - a)/(3 + a);
  // plane strain: nu = (1 - a)/4; mu = (sqrt 3 / 4)(1 + a) kn. Round-off of one sparse solve.
  const StudySpec s = hex_study();
  const auto pts = expand(s);
  const Table t = make_table(s, pts, run_all(pts, 2));
  REQUIRE(t.rows.size() == 4);
  for (const auto& r : t.rows) {
    const double a = std::get<double>(r.coords[0].value);
    REQUIRE_CLOSE(value(t, r, "phi_E_plane_stress"), 2 * std::sqrt(3.0) * (1 + a) / (3 + a), 1e-10);
    CHECK(std::abs(value(t, r, "phi_nu_plane_stress") - (1 - a) / (3 + a)) < 1e-10);
    CHECK(std::abs(value(t, r, "phi_nu_plane_strain") - (1 - a) / 4) < 1e-10);
    REQUIRE_CLOSE(value(t, r, "mu_over_kn"), std::sqrt(3.0) / 4 * (1 + a), 1e-10);
    REQUIRE_CLOSE(value(t, r, "c_s_over_sqrt_kn_rho"), std::sqrt(std::sqrt(3.0) / 4 * (1 + a)), 1e-10);
  }
}

TEST_CASE("study: hexagonal DDEM study matches the series law at every point") {
  // design.md §3 item 5: S_macro = S_DEM + S_p / (1 - n) on the hexagonal lattice (plane-stress
  // reading of both), so in plane stress 1 / E = 1 / E_DEM + (1 / Ep) / (1 - n).
  StudySpec s = hex_study();
  s.micro.plane = Plane::plane_stress;
  s.axes = {{"kt_over_kn", {0.0, 0.5}}, {"kn_over_ep", {0.01, 1.0, 10.0}}, {"nu_p", {0.0, 0.3}}};
  const auto pts = expand(s);
  const Table t = make_table(s, pts, run_all(pts, 2));
  const double n = 1 - M_PI / (2 * std::sqrt(3.0));  // porosity of the lattice
  for (const auto& r : t.rows) {
    const double a = std::get<double>(r.coords[0].value);
    const double k = std::get<double>(r.coords[1].value);
    const double e_dem = 2 * std::sqrt(3.0) * (1 + a) / (3 + a);
    REQUIRE_CLOSE(value(t, r, "phi_E_plane_stress"), 1 / (1 / e_dem + k / (1 - n)), 1e-10);
  }
}

TEST_CASE("study: scale invariance: the same Phi for kn x 1000 and radii x 10") {
  StudySpec s = small_cells();
  s.axes = {{"kt_over_kn", {0.0, 0.5}}, {"porosity", {0.1}}};
  s.realisations = 1;
  StudySpec big = s;
  big.kn *= 1000;
  big.sample.rmin *= 10;
  big.sample.rmax *= 10;
  const auto p1 = expand(s), p2 = expand(big);
  const Table a = make_table(s, p1, run_all(p1, 1)), b = make_table(big, p2, run_all(p2, 1));
  for (const char* col : {"phi_E_plane_strain", "phi_nu_plane_strain", "C66_over_kn", "phi_E_plane_stress"})
    for (std::size_t r = 0; r < a.rows.size(); ++r) {
      // The packing is the same up to the length scale (FIRE in units of rmin), so only round-off
      // of the generator and the solve separate them.
      REQUIRE_CLOSE(value(a, a.rows[r], col), value(b, b.rows[r], col), 1e-9);
    }
}
