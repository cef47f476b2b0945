// ddem bench: the speed figures of issue 12, each beside its target.
//
// Stepping speed (particle-steps per second) and memory (bytes per particle) of the explicit
// solver, for the seed sample and for tiled random samples of about 5e4 and 1e6 discs, with
// kt = 0 (translation kernel) and kt > 0 (rotation kernel), for DEM and DDEM (kn/Ep = 1,
// nu_p = 0.3, the default block_jacobi scheme: the strain kernel), with finite and small-strain
// kinematics, on one thread and on two (StepperOptions::threads); then the static path
// (experiment/elastic_constants.hpp: assembly, ordering, factorisation and the three loads, wall
// and CPU seconds) of DEM at 1e5 discs and DDEM at 1e4, kt > 0 and kt = 0 (--static-only: these
// rows alone), and the critical step (solve/critical_dt.hpp) of 1e6 discs.
//
// The measured loop is Stepper::advance alone (no probes, energies or snapshots); dt is 0.8 of
// the Gershgorin bound's step so that building the 1e6 case stays cheap. The kernels of one
// case, kinematics and kt/kn (DEM and DDEM, one and two threads) step in interleaved rounds
// (measure_together), so that the ratios between them see the same load. Every figure with a
// target carries "target" and "meets" (judged on wall-clock time, as the targets are stated); the
// targets live in one place (the constants below). On a shared machine the wall-clock figures
// are only as good as the load lets them be, so the load average at the start and the end goes
// into the JSON, and every rate row also carries particle-steps per CPU second of the process
// (on one thread: the rate the kernel reaches while it runs, nearly independent of the load; on
// more threads it counts the time spent waiting at barriers too).
//
// `--strain-schemes` measures only the DDEM step cost by strain scheme: DEM, DDEM block_jacobi
// and DDEM equilibrated in interleaved rounds (the same load) on the seed sample and the 5e4 case, with
// equilibrated over block_jacobi judged against issue 11's 2x (the condition for equilibrated
// to become the default scheme).
//
// Not measured here: the comparison with LAMMPS on the same scene, which is
// studies/bench/run.sh (the two programs run alternately; results/bench/lammps.json).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <dlfcn.h>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/data_dir.hpp"
#include "experiment/elastic_constants.hpp"
#include "experiment/initial_fields.hpp"
#include "io/json_file.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"
#include "sample/random_packing.hpp"
#include "sample/sample_spec.hpp"
#include "sample/tiling.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

namespace ddem::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of the whole process (all its threads), s.
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// The BLAS under CHOLMOD (the static rows depend on it): OpenBLAS names its build, another
// BLAS is reported as such.
std::string blas_name() {
  using GetConfig = char* (*)();
  if (void* f = dlsym(RTLD_DEFAULT, "openblas_get_config"))
    return reinterpret_cast<GetConfig>(f)();
  return "not OpenBLAS (the system's libblas.so.3)";
}

struct Case {
  std::string name;
  Sample sample;
};

// The targets of issue 12 (one core unless stated). Rate targets hold for the 5e4 case on one
// thread; the others are derived figures (below).
struct RateTarget {
  Kinematics kinematics;
  bool rotation;
  double particle_steps_per_second;
};
constexpr RateTarget kRateTargets[] = {{Kinematics::finite, false, 1.5e8},
                                       {Kinematics::finite, true, 1e8},
                                       {Kinematics::small_strain, false, 2e8},
                                       {Kinematics::small_strain, true, 1.5e8}};
constexpr double kLargeOverMedium = 2.0 / 3.0;  ///< 1e6 discs: >= 2/3 of the 5e4 rate, per kernel
constexpr double kDdemOverDem = 1.6;            ///< DDEM (block_jacobi) step <= 1.6 DEM step
constexpr double kEquilibratedOverBlockJacobi = 2;  ///< issue 11: equilibrated the default if <= 2x
constexpr double kTwoThreadSpeedup = 1.8;       ///< two threads on >= 5e4 discs
constexpr double kStaticDemSeconds = 10;        ///< static DEM at 1e5 discs
constexpr double kStaticDdemSeconds = 1;        ///< static DDEM at 1e4 discs
constexpr double kCriticalStepSeconds = 3;      ///< critical step of 1e6 discs
constexpr double kKtOverKn = 0.5;               ///< kt > 0 rows, static path and dt_cr

Material bench_material(double kt_over_kn, bool ddem, Kinematics kin,
                        StrainScheme scheme = StrainScheme::block_jacobi) {
  Material m;
  m.kn = 1e10;
  m.kt = kt_over_kn * m.kn;
  m.rho_p = 2000;
  m.kinematics = kin;
  if (ddem) {
    m.model = Model::ddem;
    m.ep = m.kn;  // kn/Ep = 1
    m.nu_p = 0.3;
    m.strain_scheme = scheme;
  }
  return m;
}

// One kernel under measurement (a model, thread count and strain scheme of a case, kinematics
// and kt/kn): its System and stepper live across the rounds of measure_together.
struct Variant {
  bool ddem = false;
  int threads = 1;
  StrainScheme scheme = StrainScheme::block_jacobi;
  std::unique_ptr<System> system;
  std::unique_ptr<Stepper> stepper;
  std::int64_t steps = 0, chunk = 1;
  double seconds = 0, cpu = 0;
};

// The variants of one case, kinematics and kt/kn measured together: kRounds rounds, in each of
// which every variant steps for its share of `seconds` in turn, so that their ratios (DDEM over
// DEM, two threads over one) see the same load even where it drifts during the run (measured
// one after the other for the whole `seconds` each, a neighbour's load on this 2-core machine
// gave two-thread speed-ups of 2.7 against a slowed one-thread row). A variant's rate is its
// particle-steps over its own stepping seconds.
constexpr int kRounds = 10;
nlohmann::json measure_together(const Case& c, double kt_over_kn, Kinematics kin,
                                std::vector<Variant> variants, double seconds) {
  for (Variant& v : variants) {
    v.system = std::make_unique<System>(c.sample, bench_material(kt_over_kn, v.ddem, kin, v.scheme));
    System& s = *v.system;
    const double lx = s.box.lx();
    apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.6 * lx, s.box.xlo}}, {});
    const double dt = 0.8 * 2 / std::sqrt(omega_max_squared_bound(s));
    StepperOptions options{dt, 0, {}};
    options.threads = v.threads;
    v.stepper = make_stepper(s, options);
    v.stepper->advance(5);  // warm up
    v.chunk = std::max<std::int64_t>(1, 2000000 / static_cast<std::int64_t>(s.n_particles()));
  }
  for (int round = 0; round < kRounds; ++round)
    for (Variant& v : variants) {
      const auto start = Clock::now();
      const double cpu_start = process_cpu_seconds();
      double elapsed = 0;
      while (elapsed < seconds / kRounds) {
        v.stepper->advance(v.chunk);
        v.steps += v.chunk;
        elapsed = seconds_since(start);
      }
      v.seconds += elapsed;
      v.cpu += process_cpu_seconds() - cpu_start;
    }
  nlohmann::json rows = nlohmann::json::array();
  for (const Variant& v : variants) {
    const System& s = *v.system;
    const double work = static_cast<double>(s.n_particles()) * static_cast<double>(v.steps);
    const double rate = work / v.seconds;
    const std::string scheme_name = v.ddem ? std::string(to_string(v.scheme)) : "";
    std::printf("%-17s %8zu %8zu %5s %5.2f %-36s %2d %11.3e %11.3e %8.1f %s\n", c.name.c_str(),
                s.n_particles(), s.n_bonds(), v.ddem ? "ddem" : "dem", kt_over_kn,
                v.stepper->kernel().c_str(), v.threads, rate, work / v.cpu, bytes_per_particle(s, *v.stepper),
                scheme_name.c_str());
    nlohmann::json row = {{"case", c.name},
                          {"particles", s.n_particles()},
                          {"bonds", s.n_bonds()},
                          {"kt_over_kn", kt_over_kn},
                          {"model", v.ddem ? "ddem" : "dem"},
                          {"kinematics", to_string(kin)},
                          {"kernel", v.stepper->kernel()},
                          {"threads", v.threads},
                          {"steps", v.steps},
                          {"rounds", kRounds},
                          {"seconds", v.seconds},
                          {"cpu_seconds", v.cpu},
                          {"particle_steps_per_second", rate},
                          {"particle_steps_per_cpu_second", work / v.cpu},
                          {"bytes_per_particle", bytes_per_particle(s, *v.stepper)}};
    if (v.ddem) row["strain_scheme"] = scheme_name;
    rows.push_back(std::move(row));
  }
  std::fflush(stdout);
  return rows;
}

Variant variant(bool ddem, int threads, StrainScheme scheme = StrainScheme::block_jacobi) {
  Variant v;
  v.ddem = ddem;
  v.threads = threads;
  v.scheme = scheme;
  return v;
}

// A figure beside its target: at least (higher is better) or at most.
nlohmann::json judged(nlohmann::json figure, const std::string& key, double target, bool at_least) {
  const double value = figure.at(key).get<double>();
  figure["target"] = target;
  figure["target_is"] = at_least ? "at_least" : "at_most";
  figure["meets"] = at_least ? value >= target : value <= target;
  return figure;
}

const nlohmann::json* find_row(const nlohmann::json& rows, const std::string& name, bool ddem,
                               const std::string& kin, double kt_over_kn, int threads) {
  for (const auto& r : rows)
    if (r["case"] == name && r["model"] == (ddem ? "ddem" : "dem") && r["kinematics"] == kin &&
        r["kt_over_kn"].get<double>() == kt_over_kn && r["threads"].get<int>() == threads)
      return &r;
  return nullptr;
}

// Targets on the rate rows and the figures derived from them (ratios, speed-ups).
nlohmann::json judge_rates(nlohmann::json& rows, const std::string& medium,
                           const std::string& large) {
  nlohmann::json derived = nlohmann::json::array();
  for (auto& r : rows) {
    if (r["threads"].get<int>() != 1) continue;
    const bool ddem = r["model"] == "ddem";
    const std::string kin = r["kinematics"];
    const double a = r["kt_over_kn"].get<double>();
    if (r["case"] == medium && !ddem)
      for (const RateTarget& t : kRateTargets)
        if (to_string(t.kinematics) == kin && t.rotation == (a > 0))
          r = judged(r, "particle_steps_per_second", t.particle_steps_per_second, true);
    if (r["case"] == large)
      if (const auto* m = find_row(rows, medium, ddem, kin, a, 1))
        r = judged(r, "particle_steps_per_second",
                   kLargeOverMedium * (*m)["particle_steps_per_second"].get<double>(), true);
  }
  for (const auto& r : rows) {
    const bool ddem = r["model"] == "ddem";
    const std::string kin = r["kinematics"], name = r["case"];
    const double a = r["kt_over_kn"].get<double>();
    const int threads = r["threads"].get<int>();
    const double rate = r["particle_steps_per_second"].get<double>();
    if (ddem && threads == 1)
      if (const auto* d = find_row(rows, name, false, kin, a, 1))
        derived.push_back(judged({{"figure", "ddem_over_dem_step_cost"}, {"case", name},
                                  {"kinematics", kin}, {"kt_over_kn", a},
                                  {"value", (*d)["particle_steps_per_second"].get<double>() / rate}},
                                 "value", kDdemOverDem, false));
    if (threads > 1 && r["particles"].get<std::size_t>() >= 50000)
      if (const auto* one = find_row(rows, name, ddem, kin, a, 1))
        derived.push_back(judged({{"figure", "thread_speedup"}, {"case", name},
                                  {"model", r["model"]}, {"kinematics", kin}, {"kt_over_kn", a},
                                  {"threads", threads},
                                  {"value", rate / (*one)["particle_steps_per_second"].get<double>()}},
                                 "value", kTwoThreadSpeedup, true));
  }
  return derived;
}

nlohmann::json time_static(const std::string& name, const Sample& sample, bool ddem,
                           double kt_over_kn, double target) {
  const double cpu0 = process_cpu_seconds();
  const ElasticConstants e =
      elastic_constants(sample, bench_material(kt_over_kn, ddem, Kinematics::finite));
  const double cpu = process_cpu_seconds() - cpu0;
  std::printf("static %-5s %-17s kt/kn %-3s %8zu discs %8zu dofs: %.2f s, %.2f cpu-s (assembly "
              "%.2f, factorisation %.2f of which ordering %.2f, solve %.2f; nnz(L) %.3g)\n",
              ddem ? "ddem" : "dem", name.c_str(), format_number(kt_over_kn).c_str(),
              e.n_particles, e.n_dofs, e.wall_seconds, cpu, e.assembly_seconds,
              e.factorisation_seconds, e.ordering_seconds, e.solve_seconds,
              static_cast<double>(e.factor_nonzeros));
  std::fflush(stdout);
  return judged({{"figure", "static_seconds"}, {"case", name}, {"model", ddem ? "ddem" : "dem"},
                 {"kt_over_kn", kt_over_kn}, {"particles", e.n_particles}, {"dofs", e.n_dofs},
                 {"factor_nonzeros", e.factor_nonzeros}, {"assembly_seconds", e.assembly_seconds},
                 {"factorisation_seconds", e.factorisation_seconds},
                 {"ordering_seconds", e.ordering_seconds},
                 {"solve_seconds", e.solve_seconds}, {"cpu_seconds", cpu},
                 {"value", e.wall_seconds}},
                "value", target, false);
}

// The critical step as a scene gets it (critical_time_step). DEM: the Lanczos iteration. DDEM,
// the default block_jacobi scheme: that, then the Lanczos iteration on its lagged update's
// period-doubling operator (solve/critical_dt.hpp); judged against the same target as DEM's at
// 1e6 discs, though measured at 5e4.
nlohmann::json time_critical_step(const Case& c, bool ddem) {
  const System s(c.sample, bench_material(kKtOverKn, ddem, Kinematics::finite));
  const auto t0 = Clock::now();
  const CriticalStep cs = critical_time_step(s);
  const double t = seconds_since(t0);
  std::printf("dt_cr %-17s %-4s %8zu discs: %.2f s (%s, %d iterations, omega_max / bound %.4f",
              c.name.c_str(), ddem ? "ddem" : "dem", s.n_particles(), t, cs.method.c_str(),
              cs.iterations, cs.omega_max / cs.omega_bound);
  if (ddem) std::printf(", %.4g of DEM's step", cs.dt_cr / cs.dt_cr_dem);
  std::printf(")\n");
  std::fflush(stdout);
  nlohmann::json row = {{"figure", "critical_step_seconds"}, {"case", c.name},
                        {"model", ddem ? "ddem" : "dem"}, {"particles", s.n_particles()},
                        {"kt_over_kn", kKtOverKn}, {"method", cs.method},
                        {"iterations", cs.iterations}, {"converged", cs.converged},
                        {"dt_cr", cs.dt_cr}, {"omega_max_over_bound", cs.omega_max / cs.omega_bound},
                        {"value", t}};
  if (ddem) {
    row["strain_scheme"] = to_string(s.strain_scheme);
    row["dt_cr_dem"] = cs.dt_cr_dem;
  }
  return judged(row, "value", kCriticalStepSeconds, false);
}

void print_judged(const nlohmann::json& rows, const nlohmann::json& derived) {
  std::printf("\n%-26s %-17s %-5s %-12s %5s %2s %11s %11s %s\n", "figure", "case", "model",
              "kinematics", "kt/kn", "th", "value", "target", "meets");
  auto line = [](const std::string& figure, const nlohmann::json& r, double value) {
    std::printf("%-26s %-17s %-5s %-12s %5s %2s %11.3e %s%10.3e %s\n", figure.c_str(),
                r.value("case", "").c_str(), r.value("model", "").c_str(),
                r.value("kinematics", "").c_str(),
                r.contains("kt_over_kn") ? format_number(r["kt_over_kn"].get<double>()).c_str() : "",
                r.contains("threads") ? std::to_string(r["threads"].get<int>()).c_str() : "",
                value, r["target_is"] == "at_least" ? ">=" : "<=", r["target"].get<double>(),
                r["meets"].get<bool>() ? "yes" : "NO");
  };
  for (const auto& r : rows)
    if (r.contains("target"))
      line("particle_steps_per_second", r, r["particle_steps_per_second"].get<double>());
  for (const auto& d : derived) line(d["figure"], d, d["value"].get<double>());
}

}  // namespace

int bench(const BenchArgs& a) {
  if (!(a.seconds > 0) || a.seconds > 3600)
    throw InputError(Problem{"--seconds", format_number(a.seconds), "must be in (0, 3600]"});
  if (!a.out.empty()) check_output_file(a.out);
  const std::string load_start = load_average();
  std::printf("load average at start: %s\n", load_start.c_str());
  std::vector<Case> cases;
  const std::string seed_path = a.seed_sample.empty() ? data_file("seed682.json") : a.seed_sample;
  nlohmann::json seed_print;
  cases.push_back({"seed682", read_sample_json(seed_path, &seed_print)});
  if (a.seed_sample.empty()) seed_print["path"] = "seed682.json in ddem's data folder";
  const RandomPackingParams rp = periodic_cell(1.003e-4, 1.449e-4, 0.1013, 2500, 2026);  // a square cell
  const auto t0 = Clock::now();
  const Sample cell = make_random_packing(rp);
  std::printf("random periodic cell: %zu discs in %.2f s\n", cell.size(), seconds_since(t0));
  // The static path: DEM at 1e5 discs, DDEM at 1e4, kt > 0 and kt = 0.
  auto static_rows = [&cell] {
    nlohmann::json rows = nlohmann::json::array();
    const Sample dem = tile(cell, 20, 2), ddem = tile(cell, 2, 2);
    for (const double a_t : {kKtOverKn, 0.0}) {
      rows.push_back(time_static("random-tiled-1e5", dem, false, a_t, kStaticDemSeconds));
      rows.push_back(time_static("random-tiled-1e4", ddem, true, a_t, kStaticDdemSeconds));
    }
    return rows;
  };
  const std::string blas = blas_name();
  std::printf("BLAS: %s\n", blas.c_str());
  const std::string isa = stepper_isa();
  std::printf("finite-kinematics passes: %s\n", isa.c_str());
  // Every mode ends alike: the rows and figures printed, the load, and the JSON document.
  auto finish = [&](const std::string& command, const nlohmann::json& rows, const nlohmann::json& derived,
                    const nlohmann::json& inputs) {
    print_judged(rows, derived);
    const std::string load_end = load_average();
    std::printf("load average at end: %s\n", load_end.c_str());
    if (!a.out.empty()) {
      nlohmann::json doc = {{"benchmark", rows},
                            {"derived", derived},
                            {"blas", blas},
                            {"stepper_isa", isa},
                            {"load_average", {{"start", load_start}, {"end", load_end}}},
                            {"provenance", provenance(command, inputs)}};
      write_json_file(a.out, doc);
    }
    return kExitOk;
  };
  auto print_header = [] {
    std::printf("%-17s %8s %8s %5s %5s %-36s %2s %11s %11s %8s %s\n", "case", "discs", "bonds",
                "model", "kt/kn", "kernel", "th", "p-steps/s", "per cpu-s", "bytes/p", "scheme");
  };
  if (a.static_only) return finish("ddem bench --static-only", nlohmann::json::array(), static_rows(), {});
  const std::string medium = "random-tiled-5e4", large = "random-tiled-1e6";
  if (a.strain_schemes) {
    // The DDEM step cost by strain scheme: DEM, DDEM block_jacobi and DDEM equilibrated
    // measured in interleaved rounds (same load) on the seed sample and the 5e4 case, one thread, for
    // each kinematics and kt; the ratios against issue 11's 2x (equilibrated over block_jacobi;
    // the 5e4 rows decide whether equilibrated can be the default) and issue 12's 1.6x.
    cases.push_back({medium, tile(cell, 20, 1)});
    print_header();
    nlohmann::json rows = nlohmann::json::array(), derived = nlohmann::json::array();
    for (const Case& c : cases)
      for (const Kinematics kin : {Kinematics::finite, Kinematics::small_strain})
        for (const double a_t : {0.0, kKtOverKn}) {
          std::vector<Variant> v;
          v.push_back(variant(false, 1));
          v.push_back(variant(true, 1, StrainScheme::block_jacobi));
          v.push_back(variant(true, 1, StrainScheme::equilibrated));
          const nlohmann::json three = measure_together(c, a_t, kin, std::move(v), a.seconds);
          const nlohmann::json &dem = three[0], &bj = three[1], &eq = three[2];
          const auto rate = [](const nlohmann::json& r) {
            return r["particle_steps_per_second"].get<double>();
          };
          const nlohmann::json where = {{"case", c.name}, {"kinematics", to_string(kin)},
                                        {"kt_over_kn", a_t}};
          auto figure = [&where](const std::string& name, const std::string& model, double value) {
            nlohmann::json f = where;
            f["figure"] = name;
            f["model"] = model;
            f["value"] = value;
            return f;
          };
          derived.push_back(judged(figure("equilibrated_over_block_jacobi", "ddem", rate(bj) / rate(eq)),
                                   "value", kEquilibratedOverBlockJacobi, false));
          derived.push_back(judged(figure("ddem_over_dem:block_jacobi", "ddem", rate(dem) / rate(bj)),
                                   "value", kDdemOverDem, false));
          derived.push_back(judged(figure("ddem_over_dem:equilibrated", "ddem", rate(dem) / rate(eq)),
                                   "value", kDdemOverDem, false));
          for (const auto* r : {&dem, &bj, &eq}) rows.push_back(*r);
        }
    return finish("ddem bench --strain-schemes", rows, derived, {});
  }
  cases.push_back({medium, tile(cell, 20, 1)});
  if (!a.quick) {
    const auto t1 = Clock::now();
    cases.push_back({large, tile(cell, 20, 20)});
    std::printf("tiling to %zu discs: %.2f s\n", cases.back().sample.size(), seconds_since(t1));
  }
  print_header();
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& c : cases)
    for (const Kinematics kin : {Kinematics::finite, Kinematics::small_strain})
      for (const double a_t : {0.0, kKtOverKn}) {
        std::vector<Variant> v;  // DEM and DDEM, on two threads too from 5e4 discs
        for (const int threads : {1, 2})
          if (threads == 1 || c.sample.size() >= 50000)
            for (const bool ddem : {false, true}) v.push_back(variant(ddem, threads));
        for (auto& r : measure_together(c, a_t, kin, std::move(v), a.seconds)) rows.push_back(std::move(r));
      }
  nlohmann::json derived = judge_rates(rows, medium, large);
  for (auto& r : static_rows()) derived.push_back(std::move(r));
  derived.push_back(time_critical_step(cases.back(), false));
  for (const Case& c : cases)
    if (c.name == medium) derived.push_back(time_critical_step(c, true));
  return finish("ddem bench", rows, derived, {{"seed_sample", seed_print}});
}

CLI::App* add_bench(CLI::App& app, BenchArgs& args) {
  CLI::App* sub = app.add_subcommand("bench", "Measure the speed figures against their targets");
  sub->add_option("--seed-sample", args.seed_sample,
                 "The seed sample file (default: seed682.json of ddem's data folder)");
  sub->add_option("--seconds", args.seconds, "Seconds per case")->capture_default_str();
  sub->add_option("-o,--out", args.out, "Also write the figures as JSON to this file");
  sub->add_flag("--quick", args.quick, "Skip the 1e6-disc case (dt_cr is then timed at 5e4)");
  sub->add_flag("--strain-schemes", args.strain_schemes,
                "Only the DDEM step cost by strain scheme (5e4 discs: DEM, block_jacobi, "
                "equilibrated in interleaved rounds)");
  sub->add_flag("--static-only", args.static_only,
                "Only the static path rows (DEM 1e5 and DDEM 1e4 discs, kt > 0 and kt = 0)");
  return sub;
}

}  // namespace ddem::cli
