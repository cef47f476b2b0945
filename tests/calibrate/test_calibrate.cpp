// calibrate/: round trips (DEM and DDEM, both readings, from wave speeds), the under-determined
// family, infeasible and bad targets through the command, determinism.
//
// The tables are built here, in-process, by the study runner on small random periodic cells
// (never results/: the tests must not depend on the shipped tables). Small cells scatter more,
// and every tolerance below is stated in units of the uncertainty the calibration itself reports
// (realisation sd + leave-one-out error of the table), so a test fails when the answer is off by
// more than the calibration claims.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>


#include "approx.hpp"
#include "command.hpp"
#include "calibrate/calibrate.hpp"
#include "calibrate/verify.hpp"
#include "core/error.hpp"
#include "experiment/elastic_constants.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"
#include "io/study_json.hpp"
#include "io/target_json.hpp"
#include "sample/sample_spec.hpp"
#include "study/runner.hpp"

using namespace ddem;
namespace fs = std::filesystem;

namespace {

constexpr double kRmin = 1.003e-4, kRmax = 1.449e-4;
constexpr std::size_t kCell = 400;  // discs per table cell: a few ms per static point

Table run_table(const StudySpec& s) {
  const auto pts = expand(s);
  RunnerOptions o;
  o.jobs = 2;
  const std::vector<PointRow> rows = run_points_in_memory(pts, o);
  for (const auto& r : rows) REQUIRE(r.ok);
  return make_table(s, pts, rows);
}

StudySpec cell_study() {
  StudySpec s;
  s.experiment = ExperimentKind::elastic;
  s.sample.kind = SampleTemplate::Kind::random_cell;
  s.sample.rmin = kRmin;
  s.sample.rmax = kRmax;
  s.sample.n_particles = kCell;
  s.realisations = 3;
  return s;
}

// DEM: porosity 0.08, 0.1, 0.12 x kt/kn 0 ... 1.
const Table& dem_table() {
  static const Table t = [] {
    StudySpec s = cell_study();
    s.axes = {{"porosity", {0.08, 0.1, 0.12}},
              {"kt_over_kn", {0.0, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0}}};
    return run_table(s);
  }();
  return t;
}

// DDEM at porosity 0.1: kt/kn x kn/Ep x nu_p (coarse: the family test needs a full box).
const Table& ddem_table() {
  static const Table t = [] {
    StudySpec s = cell_study();
    s.realisations = 2;
    s.axes = {{"porosity", {0.1}},
              {"kt_over_kn", {0.2, 0.5, 1.0}},
              {"kn_over_ep", {0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0}},
              {"nu_p", {0.0, 0.25, 0.49}}};
    return run_table(s);
  }();
  return t;
}

// E, nu of a fresh sample (seed not in the tables) with known micro parameters.
ElasticConstants simulate(const MicroParameters& m, double kn, double porosity, std::uint64_t seed) {
  const Sample s = make_sample(SampleSpec{periodic_cell(kRmin, kRmax, porosity, kCell, seed), 1, 1});
  return elastic_constants(s, to_material(m, kn, 2000));
}

CalibrationTarget target_from(const ElasticConstants& ec, Plane plane, double porosity) {
  CalibrationTarget t;
  t.name = "test";
  t.plane = plane;
  // Tolerances far below the sample's scatter: the inversion must hit the values exactly, and
  // the comparison with the truth is done against the reported uncertainty.
  t.E = TargetValue{ec.reading(plane).E, 1e-4};
  t.nu = TargetValue{ec.reading(plane).nu, 1e-4};
  t.porosity = porosity;
  t.bulk_density = 2000 * (1 - porosity);
  return t;
}

std::string slurp(const std::string& path) { return ddem::test::read_text(path); }
using Run = ddem::test::Command;
Run run_cli(const std::string& args, const std::string& dir) {
  return ddem::test::ddem("calibrate " + args, dir);
}
using ddem::test::lines;

// A scratch folder holding a tables folder with phi-dem.json (the in-process DEM table).
std::string scratch(const std::string& name) {
  const fs::path d = ddem::test::scratch("calibrate-" + name);
  fs::remove_all(d);
  fs::create_directories(d / "tables");
  std::ofstream(d / "tables" / "phi-dem.json")
      << table_json(dem_table(), nlohmann::json::object(), provenance("test", {}), 0, 1).dump();
  return d.string();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST_CASE("calibrate: DEM round trip in both readings recovers kt/kn and kn within the reported uncertainty") {
  const GridInterpolator g(dem_table());
  CalibrationTables tabs{&g, nullptr, "dem-table", ""};
  MicroParameters truth;
  truth.kt_over_kn = 0.3;
  const double kn = 3e10, porosity = 0.1;
  const ElasticConstants ec = simulate(truth, kn, porosity, 4242);
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress}) {
    const CalibrationTarget t = target_from(ec, plane, porosity);
    const CalibrationResult r = calibrate(t, tabs);
    INFO("reading " << to_string(plane) << ": kt/kn " << r.answer.micro.kt_over_kn << " +- "
                    << r.uncertainty.kt_over_kn << ", kn " << r.answer.kn << " +- "
                    << r.uncertainty.kn_rel * 100 << " %");
    REQUIRE(r.feasible);
    CHECK(r.model == Model::dem);
    CHECK_FALSE(r.under_determined);
    // The inversion reproduces the target to its (tiny) tolerance.
    CHECK(r.answer.max_residual <= 1);
    // Uncertainty is informative (not so large that any answer passes) ...
    CHECK(r.uncertainty.kt_over_kn > 0);
    CHECK(r.uncertainty.kt_over_kn < 0.15);
    CHECK(r.uncertainty.kn_rel < 0.1);
    // ... and the truth lies within 3 sigma of it (a Gaussian 3-sigma band: fails 0.3 % of the
    // time for an honest estimate; the fresh sample's seed is fixed, so the test is repeatable).
    CHECK(std::abs(r.answer.micro.kt_over_kn - truth.kt_over_kn) <= 3 * r.uncertainty.kt_over_kn);
    CHECK(std::abs(r.answer.kn / kn - 1) <= 3 * r.uncertainty.kn_rel);
    // The tolerance band of targets given to 1e-4 is narrower than the table's own uncertainty
    // (sd of nu of the 400-disc cells is ~1e-3), and not zero.
    CHECK(r.uncertainty.tolerance_band.kt_over_kn > 0);
    CHECK(r.uncertainty.tolerance_band.kt_over_kn < r.uncertainty.kt_over_kn);
    // Both readings of the prediction describe the same 2D material (design.md §1).
    const PlaneReadings pr = plane_readings(r.predicted.E_plane_stress, r.predicted.nu_plane_stress);
    // The two readings' columns are exact transforms of each other at the nodes but are
    // interpolated separately; between nodes they differ by a second-order interpolation term
    // (3.6e-5 measured here), far below the table's leave-one-out error (~1e-2).
    REQUIRE_CLOSE(pr.plane_strain.E, r.predicted.E_plane_strain, 1e-3);
    CHECK(std::abs(pr.plane_strain.nu - r.predicted.nu_plane_strain) < 1e-3);
    // NLopt ran both stages and says how they ended, in words.
    REQUIRE(r.stages.size() == 2);
    CHECK(r.stages[0].algorithm == "GN_DIRECT_L");
    CHECK(r.stages[0].evaluations > 0);
    CHECK_THAT(r.stages[1].algorithm, Catch::StartsWith("LN_COBYLA"));
    CHECK(r.stages[1].result.find("unknown") == std::string::npos);
  }
}

TEST_CASE("calibrate: from wave speeds c_l, c_s of a simulated sample back to its parameters") {
  const GridInterpolator g(dem_table());
  CalibrationTables tabs{&g, nullptr, "dem-table", ""};
  MicroParameters truth;
  truth.kt_over_kn = 0.6;
  const double kn = 1e10, porosity = 0.09, rho_p = 2000, rho = rho_p * (1 - porosity);
  const ElasticConstants ec = simulate(truth, kn, porosity, 777);
  const double mu = ec.homogenised.shear, K = ec.homogenised.bulk;
  CalibrationTarget t;
  t.name = "waves";
  t.c_l = TargetValue{std::sqrt((K + mu) / rho), 1e-4};
  t.c_s = TargetValue{std::sqrt(mu / rho), 1e-4};
  t.bulk_density = rho;
  t.porosity = porosity;
  const CalibrationResult r = calibrate(t, tabs);
  INFO("kt/kn " << r.answer.micro.kt_over_kn << " +- " << r.uncertainty.kt_over_kn << ", kn "
                << r.answer.kn << " +- " << r.uncertainty.kn_rel);
  REQUIRE(r.feasible);
  CHECK(r.uncertainty.kt_over_kn < 0.25);
  CHECK(std::abs(r.answer.micro.kt_over_kn - truth.kt_over_kn) <= 3 * r.uncertainty.kt_over_kn);
  CHECK(std::abs(r.answer.kn / kn - 1) <= 3 * r.uncertainty.kn_rel);
  // The calibrated continuum speeds are the targets (within their tolerance).
  CHECK(std::abs(r.predicted.c_l / t.c_l->value - 1) <= 1e-4);
  CHECK(std::abs(r.predicted.c_s / t.c_s->value - 1) <= 1e-4);
}

TEST_CASE("calibrate: DDEM round trip with kt/kn and nu_p known recovers kn/Ep") {
  const GridInterpolator g(ddem_table());
  CalibrationTables tabs{nullptr, &g, "", "ddem-table"};
  MicroParameters truth;
  truth.kt_over_kn = 0.5;
  truth.kn_over_ep = 0.5;
  truth.nu_p = 0.4;
  const double kn = 2e10, porosity = 0.1;
  const ElasticConstants ec = simulate(truth, kn, porosity, 999);
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress}) {
    CalibrationTarget t = target_from(ec, plane, porosity);
    t.model = ModelChoice::ddem;
    t.kt_over_kn.fixed = truth.kt_over_kn;
    t.nu_p.fixed = truth.nu_p;
    const CalibrationResult r = calibrate(t, tabs);
    INFO(to_string(plane) << ": kn/Ep " << r.answer.micro.kn_over_ep << " +- "
                          << r.uncertainty.kn_over_ep << ", kn " << r.answer.kn << " +- "
                          << r.uncertainty.kn_rel);
    REQUIRE(r.feasible);
    CHECK(r.model == Model::ddem);
    CHECK_FALSE(r.under_determined);
    REQUIRE(r.free_axes == std::vector<std::string>{"kn_over_ep"});
    CHECK(r.uncertainty.kn_over_ep < 0.5 * truth.kn_over_ep);
    CHECK(std::abs(r.answer.micro.kn_over_ep - truth.kn_over_ep) <= 3 * r.uncertainty.kn_over_ep);
    CHECK(std::abs(r.answer.kn / kn - 1) <= 3 * r.uncertainty.kn_rel);
    CHECK(r.answer.ep == Approx(r.answer.kn / r.answer.micro.kn_over_ep).epsilon(1e-12));
  }
}

TEST_CASE("calibrate: DDEM with Ep known (a nonlinear equality: kn depends on the rest) recovers nu_p and kn/Ep") {
  const GridInterpolator g(ddem_table());
  CalibrationTables tabs{nullptr, &g, "", "ddem-table"};
  MicroParameters truth;
  truth.kt_over_kn = 0.5;
  truth.kn_over_ep = 0.5;
  truth.nu_p = 0.4;
  const double kn = 2e10, porosity = 0.1, ep = kn / truth.kn_over_ep;
  const ElasticConstants ec = simulate(truth, kn, porosity, 999);
  CalibrationTarget t = target_from(ec, Plane::plane_strain, porosity);
  t.model = ModelChoice::ddem;
  t.kt_over_kn.fixed = truth.kt_over_kn;
  t.ep.fixed = ep;
  const CalibrationResult r = calibrate(t, tabs);
  INFO("kn/Ep " << r.answer.micro.kn_over_ep << " +- " << r.uncertainty.kn_over_ep << ", nu_p "
                << r.answer.micro.nu_p << " +- " << r.uncertainty.nu_p << ", Ep " << r.answer.ep);
  REQUIRE(r.feasible);
  CHECK_FALSE(r.under_determined);
  // The equality holds to its stated tolerance (1e-6 relative in Ep).
  CHECK(std::abs(r.answer.ep / ep - 1) <= 1e-6);
  CHECK(r.answer.max_residual <= 1);
  CHECK(std::abs(r.answer.micro.nu_p - truth.nu_p) <= 3 * r.uncertainty.nu_p + 1e-9);
  CHECK(std::abs(r.answer.micro.kn_over_ep - truth.kn_over_ep) <= 3 * r.uncertainty.kn_over_ep + 1e-9);
  // A bound instead: Ep at least twice the truth excludes it; the answer (or, if no answer
  // reaches the target, the best fit) respects the bound.
  t.ep = KnownParameter{};
  t.ep.min = 2 * ep;
  const CalibrationResult b = calibrate(t, tabs);
  INFO("bounded: feasible " << b.feasible << ", Ep " << b.answer.ep);
  CHECK(b.answer.ep >= 2 * ep * (1 - 1e-8));
}

TEST_CASE("calibrate: an under-determined DDEM target (E and nu only) reports a family containing the true point") {
  const GridInterpolator g(ddem_table());
  CalibrationTables tabs{nullptr, &g, "", "ddem-table"};
  MicroParameters truth;
  truth.kt_over_kn = 0.5;
  truth.kn_over_ep = 0.3;
  truth.nu_p = 0.35;
  truth.plane = Plane::plane_strain;
  const double kn = 1e10, porosity = 0.1, rho = 2000 * (1 - porosity);
  // The table's own values at the true point: the truth is then exactly on the family's surface
  // and the test checks the sampler, not the sample scatter (the round trips check that).
  const Prediction p = predict(g, truth, kn, porosity, rho);
  CalibrationTarget t;
  t.name = "family";
  t.model = ModelChoice::ddem;
  t.E = TargetValue{p.E_plane_strain, 1e-3};
  t.nu = TargetValue{p.nu_plane_strain, 1e-3};
  t.bulk_density = rho;
  t.porosity = porosity;
  const CalibrationResult r = calibrate(t, tabs);
  REQUIRE(r.feasible);
  CHECK(r.under_determined);
  CHECK(r.free_axes.size() == 3);
  REQUIRE(r.family.size() >= 10);
  CHECK_FALSE(r.pick_rule.empty());
  // Scaled coordinates of the search (sqrt kt/kn, log10 kn/Ep, nu_p over the table's box).
  auto scaled = [&](const MicroParameters& m) {
    return std::vector<double>{(std::sqrt(m.kt_over_kn) - std::sqrt(0.2)) / (1 - std::sqrt(0.2)),
                               (std::log10(m.kn_over_ep) + 2) / 3, m.nu_p / 0.49};
  };
  const auto x0 = scaled(truth);
  double nearest = 1e9;
  for (const Candidate& c : r.family) {
    // Every member reaches the target (the table's prediction at the member).
    const Prediction q = predict(g, c.micro, c.kn, porosity, rho);
    CHECK(std::abs(q.nu_plane_strain - t.nu->value) <= t.nu->tolerance);
    CHECK(std::abs(q.E_plane_strain / t.E->value - 1) <= t.E->tolerance);
    const auto x = scaled(c.micro);
    double d2 = 0;
    for (std::size_t i = 0; i < 3; ++i) d2 += (x[i] - x0[i]) * (x[i] - x0[i]);
    nearest = std::min(nearest, std::sqrt(d2));
  }
  // Members are roots on the edges of an 11^3 scan grid (spacing 0.1): a surface through a grid
  // cell has a root on one of its edges within the cell's diagonal, sqrt(3) x 0.1.
  CHECK(nearest <= 0.18);
  // The family is a surface, not the whole box: a different nu picks other members.
  CHECK(r.family.size() < 3 * 11 * 11 * 10);
  // Knowing kt/kn and nu_p picks the true point.
  t.kt_over_kn.fixed = truth.kt_over_kn;
  t.nu_p.fixed = truth.nu_p;
  const CalibrationResult k = calibrate(t, tabs);
  REQUIRE(k.feasible);
  CHECK_FALSE(k.under_determined);
  // Solved in log10(kn/Ep): an exact table value gives the truth to the polish's tolerance.
  CHECK(k.answer.micro.kn_over_ep == Approx(truth.kn_over_ep).epsilon(1e-3));
}

TEST_CASE("calibrate: same target, same answer, bit for bit") {
  const GridInterpolator g(dem_table());
  CalibrationTables tabs{&g, nullptr, "dem-table", ""};
  const ElasticConstants ec = simulate(MicroParameters{0.45}, 1e10, 0.11, 31);
  const CalibrationTarget t = target_from(ec, Plane::plane_strain, 0.11);
  const CalibrationResult a = calibrate(t, tabs), b = calibrate(t, tabs);
  CHECK(a.answer.micro.kt_over_kn == b.answer.micro.kt_over_kn);
  CHECK(a.answer.kn == b.answer.kn);
  CHECK(a.uncertainty.kt_over_kn == b.uncertainty.kt_over_kn);
  CHECK(a.stages[0].evaluations == b.stages[0].evaluations);
  CHECK(a.stages[1].evaluations == b.stages[1].evaluations);
}

TEST_CASE("calibrate: an infeasible target gives the reachable range, exit 4 and no calibrated.json") {
  const std::string d = scratch("infeasible");
  write(d + "/target.json", R"({"model": "dem", "E": 2e10, "nu": 0.45, "density": {"bulk": 2300},
                                "porosity": 0.1})");
  const Run r = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/tables -q", d);
  INFO(r.err);
  CHECK(r.code == 4);
  CHECK_FALSE(fs::exists(d + "/out/calibrated.json"));
  CHECK(fs::exists(d + "/out/infeasible.json"));
  CHECK_THAT(r.err, Catch::Contains("no model reaches the target"));
  CHECK_THAT(r.err, Catch::Contains("reachable with dem at porosity 0.1: nu (plane_strain) in ["));
  CHECK_THAT(r.err, Catch::Contains("DDEM with nu_p above the target"));
  // The reachable range reported is the table's: its upper end is Phi_nu at kt/kn = 0.
  const GridInterpolator g(dem_table());
  const double nu_max = g.value(g.table().column("phi_nu_plane_strain"), {0.1, 0.0});
  const auto j = nlohmann::json::parse(slurp(d + "/out/infeasible.json"));
  const auto& reach = j["attempts"][0]["reachable"][0];
  CHECK(reach["max"].get<double>() == Approx(nu_max).epsilon(1e-9));
  CHECK(reach["max"].get<double>() < 0.45);
  fs::remove_all(d);
}

TEST_CASE("calibrate: bad targets give one line per problem and exit 2") {
  const std::string d = scratch("bad");
  struct Case {
    std::string text;
    std::vector<std::string> expected;  // one line each (in any order: the schema's own order)
  };
  const std::vector<Case> cases = {
      {R"({"E": -3e9, "model": "ddme", "porosity": 0.1})",
       {"/E = -3e9: must be >= 1e-30", "/density: missing required key",
        "/model = \"ddme\": unknown; expected one of: dem, ddem, auto"}},
      {R"({"E": 2e10, "nu": 0.5, "density": {"bulk": 2000}, "porosity": 0.1,
           "known": {"kt_over_kn": {"value": 0.5, "min": 0.1}}})",
       {"/nu = 0.5: must be in (-1, 0.5) in the plane_strain reading",
        "/known/kt_over_kn: both fixed and bounded"}},
      {R"({"plane": "plane_stress", "E": 2e10, "nu": 1.0, "density": {"bulk": 2000}, "porosity": 0.1})",
       {": must be < 1"}},
      {R"({"E": 2e10, "nu": 0.2, "density": {}, "porosity": 0.1})",
       {"/density: must have exactly one of: bulk, particle"}},
      {R"({"model": "dem", "E": 2e10, "nu": 0.2, "density": {"bulk": 2000}, "porosity": 0.1,
           "known": {"kt_over_kn": 5}})",
       {"/known/kt_over_kn = 5: outside the table's [0, 1]"}},
      // scales whose kn, rho_p or wave speeds would overflow (calibrated.json held c_l = null,
      // scene.json a kn no scene accepts): refused up front
      {R"({"E": 1e308, "nu": 0.2, "density": {"bulk": 1e-308}, "porosity": 0.1})",
       {"/E = 1e308: must be <= 1e28", "/density/bulk = 1e-308: must be >= 1e-30"}},
      {R"({"c_l": 1e300, "density": {"particle": 2000}, "porosity": 0.1})", {"/c_l = 1e300: must be <= 1e14"}},
      // a porosity no packing has: refused in the target, not in a table study it would start
      {R"({"E": 2e10, "nu": 0.2, "density": {"bulk": 2000}, "porosity": 0})",
       {"/porosity = 0: must be > 0"}},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string f = d + "/bad" + std::to_string(k) + ".json";
    write(f, cases[k].text);
    const Run r = run_cli(f + " -o " + d + "/out" + std::to_string(k) + " --tables " + d + "/tables -q", d);
    INFO("case " << k << ":\n" << r.err);
    CHECK(r.code == 2);
    const auto ls = lines(r.err);
    REQUIRE(ls.size() == cases[k].expected.size());
    for (const auto& l : ls) CHECK_THAT(l, Catch::StartsWith(f + ": "));
    for (const auto& e : cases[k].expected) {
      std::size_t n = 0;
      for (const auto& l : ls) n += l.find(e) != std::string::npos ? 1 : 0;
      INFO("expected once: " << e);
      CHECK(n == 1);
    }
    CHECK_FALSE(fs::exists(d + "/out" + std::to_string(k)));  // nothing written
  }
  fs::remove_all(d);
}

TEST_CASE("calibrate: the command writes calibrated.json and a scene, and a rerun gives the same answer") {
  const std::string d = scratch("cli");
  write(d + "/target.json", R"({"E": 1.5e10, "nu": 0.2, "density": {"bulk": 2300}, "porosity": 0.1,
                                "verification": {"enabled": false}})");
  const Run a = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/tables -q", d);
  INFO(a.err);
  REQUIRE(a.code == 0);
  const auto ja = nlohmann::json::parse(slurp(d + "/out/calibrated.json"));
  CHECK(fs::exists(d + "/out/scene.json"));
  CHECK(ja["verification"].is_null());
  CHECK(ja["micro"]["kn"]["unit"] == "Pa");
  // Into the same folder again (ddem made it), and the answer is bit-identical.
  const Run b = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/tables -q", d);
  REQUIRE(b.code == 0);
  const auto jb = nlohmann::json::parse(slurp(d + "/out/calibrated.json"));
  CHECK(ja["micro"] == jb["micro"]);
  CHECK(ja["predicted"] == jb["predicted"]);
  // A folder ddem did not make is refused.
  fs::create_directories(d + "/foreign");
  write(d + "/foreign/mine.txt", "x");
  const Run c = run_cli(d + "/target.json -o " + d + "/foreign --tables " + d + "/tables -q", d);
  CHECK(c.code == 2);
  CHECK(slurp(d + "/foreign/mine.txt") == "x");
  fs::remove_all(d);
}

TEST_CASE("calibrate: a porosity outside the table is computed with the runner, cached, and verified") {
  const std::string d = scratch("missing");
  // Porosity 0.15 is outside the test table's [0.08, 0.12]: its 8 kt/kn x 3 realisations of
  // 400 discs are run into out/tables/. Verification on small cells and a short strip.
  write(d + "/target.json", R"({"E": 1.2e10, "nu": 0.15, "density": {"bulk": 2100}, "porosity": 0.15,
                                "verification": {"n_particles": 400, "realisations": 2,
                                                 "wavelength_over_diameter": 10}})");
  const Run a = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/tables --jobs 2", d);
  INFO(a.err);
  // 0, or 6 when the verification on these tiny samples misses a tolerance (it is recorded).
  REQUIRE((a.code == 0 || a.code == 6));
  CHECK_THAT(a.err, Catch::Contains("porosity 0.15 outside"));
  const std::string cache = d + "/out/tables/phi-dem-porosity-0.15";
  REQUIRE(fs::exists(cache + "/table.json"));
  const auto j = nlohmann::json::parse(slurp(d + "/out/calibrated.json"));
  CHECK(j["table"] == cache + "/table.json");
  CHECK(j["porosity"] == 0.15);
  // The computed table is that porosity's: the answer reproduces the target from it.
  const Table t = read_table(cache + "/table.json");
  CHECK(t.rows.size() == 8);
  for (const auto& r : j["residuals"])
    CHECK(std::abs(r["residual"].get<double>()) <= r["tolerance"].get<double>());
  // Verification ran, static and both waves, each with its time and error.
  const auto& v = j["verification"];
  REQUIRE(v.is_object());
  CHECK(v["pass"].get<bool>() == (a.code == 0));
  CHECK(v["static"]["realisations"] == 2);
  CHECK(std::isfinite(v["static"]["E_error"].get<double>()));
  REQUIRE(v["waves"].size() == 2);
  for (const auto& w : v["waves"]) {
    CHECK(w["ok"] == true);
    CHECK(w["seconds"].get<double>() > 0);
    // The measured speed is close to the strip's own prediction (dispersion at 10 diameters
    // per wavelength and estimator error stay within 10 %; design.md §4).
    CHECK(std::abs(w["error_vs_strip"].get<double>()) < 0.1);
  }
  CHECK_THAT(v["verdict"].get<std::string>(), Catch::Contains("static"));
  CHECK_THAT(a.out, Catch::Contains("verification: "));
  // A rerun reuses the cached points: the journal does not grow.
  const auto size = fs::file_size(cache + "/journal.jsonl");
  const Run b = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/tables -q --no-verify", d);
  REQUIRE(b.code == 0);
  CHECK(fs::file_size(cache + "/journal.jsonl") == size);
  const auto jb = nlohmann::json::parse(slurp(d + "/out/calibrated.json"));
  CHECK(jb["micro"] == j["micro"]);
  CHECK(jb["verification"].is_null());
  fs::remove_all(d);
}

TEST_CASE("calibrate: a given sample file gets its own table points and gives back its parameters") {
  const std::string d = scratch("file");
  // The seed strip's own moduli at kt/kn = 0.35 (a node of the test table's kt/kn grid, which
  // the computed points share): PCHIP passes through its nodes, so the inversion must return
  // kt/kn = 0.35 and kn to the polish's tolerance, not merely within the scatter.
  const std::string file = std::string(DDEM_DATA_DIR) + "/seed682.json";
  const Sample seed = read_sample_json(file);
  MicroParameters m;
  m.kt_over_kn = 0.35;
  const double kn = 2e10;
  const StripModuli sm = strip_moduli(seed, to_material(m, kn, 2000));
  const double n = compute_stats(seed).porosity;
  nlohmann::json target = {{"model", "dem"},
                           {"E", sm.isotropic.plane_strain.E},
                           {"E_tolerance", 1e-6},
                           {"nu", sm.isotropic.plane_strain.nu},
                           {"nu_tolerance", 1e-6},
                           {"density", {{"particle", 2000}}},
                           {"porosity", n},
                           {"sample", {{"file", file}}}};
  write(d + "/target.json", target.dump());
  const Run r = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/tables -q", d);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(slurp(d + "/out/calibrated.json"));
  CHECK(j["micro"]["kt_over_kn"]["value"].get<double>() == Approx(0.35).margin(1e-4));
  CHECK(j["micro"]["kn"]["value"].get<double>() == Approx(kn).epsilon(1e-4));
  CHECK(j["verification"].is_null());  // a given sample has no fresh realisations
  // The same output folder with a table of another kt/kn grid (kt/kn 0.05 dropped): its cache
  // of computed points is extended, not refused (it is this output's own), and nothing new is
  // computed, since the new grid's points are all in it.
  Table coarser = dem_table();
  auto keep = [](const std::vector<Coordinate>& coords) {
    for (const auto& c : coords)
      if (c.axis == "kt_over_kn" && std::get<double>(c.value) == 0.05) return false;
    return true;
  };
  coarser.rows.erase(std::remove_if(coarser.rows.begin(), coarser.rows.end(),
                                    [&](const AggregateRow& r) { return !keep(r.coords); }),
                     coarser.rows.end());
  coarser.points.erase(std::remove_if(coarser.points.begin(), coarser.points.end(),
                                      [&](const PointRow& p) { return !keep(p.coords); }),
                       coarser.points.end());
  fs::create_directories(d + "/coarser");
  std::ofstream(d + "/coarser/phi-dem.json")
      << table_json(coarser, nlohmann::json::object(), provenance("test", {}), 0, 1).dump();
  const std::string journal = d + "/out/tables/phi-dem-sample-seed682/journal.jsonl";
  REQUIRE(fs::exists(journal));
  const auto lines = fs::file_size(journal);
  const Run again = run_cli(d + "/target.json -o " + d + "/out --tables " + d + "/coarser -q", d);
  INFO(again.err);
  REQUIRE(again.code == 0);
  CHECK(fs::file_size(journal) == lines);
  const auto ja = nlohmann::json::parse(slurp(d + "/out/calibrated.json"));
  CHECK(ja["micro"]["kt_over_kn"]["value"].get<double>() == Approx(0.35).margin(1e-4));
  fs::remove_all(d);
}
