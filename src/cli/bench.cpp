// ddem bench: stepping speed (particle-steps per second, one core) and memory (bytes per
// particle) of the explicit solver, for the seed sample and for tiled random samples of about
// 5e4 and 1e6 discs, with kt = 0 (translation kernel) and kt > 0 (rotation kernel), for DEM and
// DDEM (kn/Ep = 1, nu_p = 0.3: the strain kernel), with finite and small-strain kinematics.
//
// The measured loop is Stepper::advance alone (no probes, energies or snapshots); dt is 0.8 of
// the Gershgorin bound's step so that building the 1e6 case stays cheap.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/data_dir.hpp"
#include "experiment/initial_fields.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"
#include "sample/random_packing.hpp"
#include "sample/tiling.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

namespace ddem::cli {
namespace {

struct Case {
  std::string name;
  Sample sample;
};

nlohmann::json measure(const Case& c, double kt_over_kn, bool ddem, Kinematics kin, double seconds) {
  using Clock = std::chrono::steady_clock;
  Material m;
  m.kn = 1e10;
  m.kt = kt_over_kn * m.kn;
  m.rho_p = 2000;
  m.kinematics = kin;
  if (ddem) {
    m.model = Model::ddem;
    m.ep = m.kn;  // kn/Ep = 1
    m.nu_p = 0.3;
  }
  System s(c.sample, m);
  const double lx = s.box.lx();
  apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.6 * lx, s.box.xlo}}, {});
  const double dt = 0.8 * 2 / std::sqrt(omega_max_squared_bound(s));
  auto stepper = make_stepper(s, StepperOptions{dt, 0, {}});
  stepper->advance(5);  // warm up
  std::int64_t steps = 0, chunk = std::max<std::int64_t>(1, 2000000 / static_cast<std::int64_t>(s.n_particles()));
  const auto start = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    stepper->advance(chunk);
    steps += chunk;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  const double rate = static_cast<double>(s.n_particles()) * static_cast<double>(steps) / elapsed;
  std::printf("%-18s %9zu %9zu %5s %6.2f %-43s %12.3e %10.1f\n", c.name.c_str(), s.n_particles(),
              s.n_bonds(), ddem ? "ddem" : "dem", kt_over_kn, stepper->kernel().c_str(), rate,
              s.bytes_per_particle());
  std::fflush(stdout);
  return {{"case", c.name},           {"particles", s.n_particles()},
          {"bonds", s.n_bonds()},     {"kt_over_kn", kt_over_kn},
          {"model", ddem ? "ddem" : "dem"},  {"kinematics", to_string(kin)},
          {"kernel", stepper->kernel()}, {"steps", steps},
          {"seconds", elapsed},       {"particle_steps_per_second", rate},
          {"bytes_per_particle", s.bytes_per_particle()}};
}

}  // namespace

int bench(const BenchArgs& a) {
  if (!(a.seconds > 0) || a.seconds > 3600)
    throw InputError("--seconds = " + format_number(a.seconds) + ": must be in (0, 3600]");
  if (!a.out.empty()) check_output_file(a.out);
  std::vector<Case> cases;
  const std::string seed_path = a.seed_sample.empty() ? data_file("seed682.json") : a.seed_sample;
  cases.push_back({"seed682", read_sample_json(seed_path)});
  nlohmann::json seed_print = file_fingerprint(seed_path);
  if (a.seed_sample.empty()) seed_print["path"] = "seed682.json in ddem's data folder";
  RandomPackingParams rp;
  rp.rmin = 1.003e-4;
  rp.rmax = 1.449e-4;
  rp.porosity = 0.1013;
  rp.periodic_x = rp.periodic_y = true;
  rp.seed = 2026;
  rp.n_particles = 2500;
  rp.fit = PorosityFit::adjust_ly;
  rp.lx = 50 * 2 * 1.226e-4;  // about square cell of 2500 discs
  const auto t0 = std::chrono::steady_clock::now();
  const Sample cell = make_random_packing(rp);
  const double t_cell = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("random periodic cell: %zu discs in %.2f s\n", cell.size(), t_cell);
  cases.push_back({"random-tiled-5e4", tile(cell, 20, 1)});
  if (!a.quick) {
    const auto t1 = std::chrono::steady_clock::now();
    cases.push_back({"random-tiled-1e6", tile(cell, 20, 20)});
    std::printf("tiling to %zu discs: %.2f s\n", cases.back().sample.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  }
  std::printf("%-18s %9s %9s %5s %6s %-43s %12s %10s\n", "case", "particles", "bonds", "model",
              "kt/kn", "kernel", "p-steps/s", "bytes/p");
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& c : cases)
    for (const Kinematics kin : {Kinematics::finite, Kinematics::small_strain})
      for (const bool ddem : {false, true})
        for (const double a_t : {0.0, 0.5})
          rows.push_back(measure(c, a_t, ddem, kin, a.seconds));
  if (!a.out.empty()) {
    nlohmann::json doc = {{"benchmark", rows},
                          {"provenance", provenance("ddem bench", {{"seed_sample", seed_print}})}};
    write_text_file(a.out, doc.dump(2) + "\n");
  }
  return kExitOk;
}

CLI::App* add_bench(CLI::App& app, BenchArgs& args) {
  CLI::App* sub = app.add_subcommand("bench", "Measure particle-steps/s and bytes/particle");
  sub->add_option("--seed-sample", args.seed_sample,
                 "The seed sample file (default: seed682.json of ddem's data folder)");
  sub->add_option("--seconds", args.seconds, "Seconds per case")->capture_default_str();
  sub->add_option("-o,--out", args.out, "Also write the figures as JSON to this file");
  sub->add_flag("--quick", args.quick, "Skip the 1e6-disc case");
  return sub;
}

}  // namespace ddem::cli
