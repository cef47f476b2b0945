// ddem wave-convergence [-o FILE.csv]: the wave test's velocity error against run time (issue:
// wave propagation, "Error against run time"). The seed-like strip (16.5 mm, porosity 0.10132,
// periodic in y, right edge fixed) at refinement f = 1, 2, 4 (radii / f, f^2 x 682 discs, same
// strip), shear pulse A = 0.01 mm, L = 10 mm, kt/kn = 0.5, dt = safety x dt_cr for safety in
// {0.2, 0.4, 0.8, 0.95}; per estimator and receiver kind: the measured c, its error against the
// strip's own continuum prediction, and the run's wall time.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "experiment/wave.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "sample/random_packing.hpp"

namespace ddem::cli {

int wave_convergence(const WaveConvergenceArgs& args) {
  const double kt_over_kn = 0.5;
  std::ostringstream csv;
  csv.precision(10);
  csv << "# "
      << provenance("ddem wave-convergence -o " + args.out,
                    {{"strip", "16.5 mm x ~2.2 mm, porosity 0.10132, periodic y, right edge fixed"},
                     {"radii", "U[1.003e-4, 1.449e-4] / refinement"},
                     {"pulse", "shear, A = 1e-5 m, L = 0.01 m"},
                     {"kt_over_kn", kt_over_kn},
                     {"kn", 1e10},
                     {"rho_p", 2000}})
             .dump()
      << "\n";
  csv << "refinement,n_particles,safety,estimator,receivers,c,stddev,c_predicted,error,"
         "abs_error,wall_seconds,steps,sample_seconds\n";
  for (const int f : {1, 2, 4}) {
    RandomPackingParams rp;
    rp.rmin = 1.003e-4 / f;
    rp.rmax = 1.449e-4 / f;
    rp.lx = 0.0165;
    rp.ly = 0.0022;
    rp.porosity = 0.10132;
    rp.periodic_x = false;
    rp.periodic_y = true;
    rp.n_particles = static_cast<std::size_t>(682 * f * f);
    rp.seed = 682;
    const auto t0 = std::chrono::steady_clock::now();
    const Sample sample = make_random_packing(rp);
    const double sample_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const double safety : {0.2, 0.4, 0.8, 0.95}) {
      WaveTest t;
      t.scene.sample = sample;
      t.scene.material.kn = 1e10;
      t.scene.material.kt = kt_over_kn * 1e10;
      t.scene.material.rho_p = 2000;
      t.scene.fixed_edges = {Edge::right};
      t.scene.edge_tolerance = 0.05 * rp.rmin;
      t.scene.safety = safety;
      t.scene.initial_displacement = {CosinePulse{Axis::y, 1e-5, 0.01, 0.0}};
      const WaveResult w = run_wave(t);
      for (const WaveEstimate& e : w.estimates)
        csv << f << "," << sample.size() << "," << safety << "," << to_string(e.estimator) << ","
            << (e.bands ? "bands" : "particles") << "," << e.velocity.mean << ","
            << e.velocity.stddev << "," << w.prediction.c << "," << e.error << ","
            << std::abs(e.error) << "," << w.run.wall_seconds << "," << w.run.steps << ","
            << sample_seconds << "\n";
      std::cerr << "ddem wave-convergence: refinement " << f << " (" << sample.size()
                << " discs), safety " << safety << ": " << w.run.steps << " steps, "
                << w.run.wall_seconds << " s\n";
    }
  }
  const std::filesystem::path parent = std::filesystem::path(args.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_text_file(args.out, csv.str());
  std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

CLI::App* add_wave_convergence(CLI::App& app, WaveConvergenceArgs& args) {
  CLI::App* sub = app.add_subcommand(
      "wave-convergence", "Wave-velocity error against run time, refinement and dt safety");
  sub->add_option("-o,--out", args.out, "CSV file")->capture_default_str();
  return sub;
}

}  // namespace ddem::cli
