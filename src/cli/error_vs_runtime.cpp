// ddem error-vs-runtime [-o DIR] [--quick]: the elastic constants' error against run time
// (issue 4, "Error against run time"). Random periodic packings (radii U[1.003e-4, 1.449e-4] m,
// porosity 0.10132, square cells periodic in x and y) of about 250, 1000, 4000 and 16000 discs,
// 4 seeds each (plus one 10^4-disc sample, the timing target); per sample and kt/kn in
// {0.5, 0}: the static path (experiment/elastic_constants.hpp) and the quasi-static path
// (experiment/quasi_static.hpp), their wall time and E, nu in both plane readings, and the
// deviation of each from the converged value = the mean of the static path over the seeds at
// the largest size. Written to DIR/error-vs-runtime.csv (provenance JSON in its first line).
//
// What each path's numbers are (stated in the provenance too):
//  * static: E, nu of the isotropic projection of the homogenised stiffness; wall time = the
//    whole path on a given sample (assembly, AMD + LDL^T factorisation, 3 solves, stresses),
//    the fastest of kStaticRepeats runs (the machine is shared: the minimum is the cost, the rest
//    is other processes' noise); one thread.
//  * quasi_static: the classic test with its default options (finite kinematics, strain 1e-4 in
//    3 increments, Cundall alpha 0.7, dt = 0.8 dt_cr(damped), ramps of 2 wave crossings,
//    equilibrium at a mean force ratio 1e-6, lateral stress servo gain 0.5), run along x and
//    along y; E, nu = the mean of the two directional (uniaxial-stress) results, wall time = the
//    sum of the two runs. qs_vs_static_* columns: its deviation from the static path's own
//    directional moduli on the same sample (its numerical error, free of sample scatter).
//    At the largest size the first kQsSeedsAtLargest seeds run this path: all 4 (measured: the
//    whole run takes ~4 min on this 2-core machine, 16000 discs ~30 s per sample and kt/kn;
//    lower it to cap the budget, the provenance records it).
// --quick: sizes 250 and 1000, 2 seeds, one static repeat (a smoke test, ~2 s).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "experiment/elastic_constants.hpp"
#include "experiment/quasi_static.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "sample/random_packing.hpp"

namespace ddem::cli {
namespace {

constexpr double kRmin = 1.003e-4, kRmax = 1.449e-4;  // the seed's radii (m)
constexpr double kPorosity = 0.10132;                   // the seed's porosity
constexpr double kKn = 1e9, kRhoP = 2000;               // E/kn and nu do not depend on them
constexpr int kStaticRepeats = 3;
constexpr int kQsSeedsAtLargest = 4;
constexpr std::size_t kTargetSize = 10000;  // issue 4's timing target: 10^4 discs, seed 1 only

struct Readings {
  double e_pe = 0, nu_pe = 0, e_ps = 0, nu_ps = 0;  // E/kn and nu, plane strain and plane stress
};

struct Row {
  std::size_t n = 0;
  std::uint64_t seed = 0;
  std::string path;
  double a = 0;
  double wall = 0;
  Readings r;
  Readings vs_same;  // quasi_static: deviation from the static directional moduli, same sample
  double z = 0, porosity = 0;
  std::int64_t steps = 0;
  std::size_t dofs = 0;
};

// A square periodic cell of about n discs at the seed's radii: the side from the expected disc
// area, then scale_radii makes the porosity exact (the radii move by well under 1 %).
Sample packing(std::size_t n, std::uint64_t seed) {
  RandomPackingParams p;
  p.rmin = kRmin;
  p.rmax = kRmax;
  const double mean_r2 = (kRmin * kRmin + kRmin * kRmax + kRmax * kRmax) / 3;
  p.lx = p.ly = std::sqrt(static_cast<double>(n) * M_PI * mean_r2 / (1 - kPorosity));
  p.porosity = kPorosity;
  p.periodic_x = p.periodic_y = true;
  p.n_particles = n;
  p.seed = seed;
  p.fit = PorosityFit::scale_radii;
  return make_random_packing(p);
}

Material material(double a) {
  Material m;
  m.kn = kKn;
  m.kt = a * kKn;
  m.rho_p = kRhoP;
  return m;
}

Readings readings(const PlaneReadings& p) {
  return Readings{p.plane_strain.E / kKn, p.plane_strain.nu, p.plane_stress.E / kKn,
                  p.plane_stress.nu};
}
Readings mean(const Readings& x, const Readings& y) {
  return Readings{0.5 * (x.e_pe + y.e_pe), 0.5 * (x.nu_pe + y.nu_pe), 0.5 * (x.e_ps + y.e_ps),
                  0.5 * (x.nu_ps + y.nu_ps)};
}
// Relative error in E, absolute error in nu.
Readings deviation(const Readings& x, const Readings& ref) {
  return Readings{x.e_pe / ref.e_pe - 1, x.nu_pe - ref.nu_pe, x.e_ps / ref.e_ps - 1,
                  x.nu_ps - ref.nu_ps};
}

}  // namespace

int error_vs_runtime(const ErrorVsRuntimeArgs& args) {
  std::vector<std::size_t> sizes = {250, 1000, 4000, 16000};
  std::vector<std::uint64_t> seeds = {1, 2, 3, 4};
  int repeats = kStaticRepeats;
  bool target = true;
  if (args.quick) {
    sizes = {250, 1000};
    seeds = {1, 2};
    repeats = 1;
    target = false;
  }
  const std::vector<double> kt_over_kn = {0.5, 0.0};
  const std::size_t largest = sizes.back();
  std::vector<std::pair<std::size_t, std::uint64_t>> samples;
  for (const std::size_t n : sizes)
    for (const std::uint64_t seed : seeds) samples.emplace_back(n, seed);
  if (target) samples.emplace_back(kTargetSize, 1);
  std::sort(samples.begin(), samples.end());

  std::vector<Row> rows;
  for (const auto& [n, seed] : samples) {
    const auto t0 = std::chrono::steady_clock::now();
    const Sample sample = packing(n, seed);
    const double gen = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SampleStats st = compute_stats(sample);
    std::cerr << "ddem error-vs-runtime: " << sample.size() << " discs, seed " << seed
              << ": packed in " << gen << " s, Z = " << st.mean_coordination << "\n";
    const auto seed_rank = std::find(seeds.begin(), seeds.end(), seed) - seeds.begin();
    const bool run_qs = n != largest || seed_rank < kQsSeedsAtLargest;
    for (const double a : kt_over_kn) {
      const Material m = material(a);
      Row s;
      s.n = sample.size();
      s.seed = seed;
      s.path = "static";
      s.a = a;
      s.z = st.mean_coordination;
      s.porosity = st.porosity;
      ElasticConstants ec;
      s.wall = 1e300;
      for (int k = 0; k < repeats; ++k) {
        ec = elastic_constants(sample, m);
        s.wall = std::min(s.wall, ec.wall_seconds);
      }
      s.r = readings(ec.homogenised.isotropic);
      s.dofs = ec.n_dofs;
      rows.push_back(s);
      std::cerr << "  kt/kn = " << a << ": static " << s.wall << " s (" << ec.n_dofs
                << " dofs), E/kn = " << s.r.e_pe << ", nu = " << s.r.nu_pe << " (plane strain)\n";
      if (!run_qs) continue;
      Row q = s;
      q.path = "quasi_static";
      q.dofs = 0;
      q.wall = 0;
      Readings dir[2], ref[2];
      for (const int axis : {0, 1}) {
        QuasiStaticOptions o;
        o.axis = axis;
        const QuasiStaticResult r = quasi_static_periodic(sample, m, o);
        dir[axis] = readings(r.moduli);
        ref[axis] = readings(uniaxial_stress_moduli(ec.homogenised, axis));
        q.wall += r.wall_seconds;
        q.steps += r.steps;
      }
      q.r = mean(dir[0], dir[1]);
      q.vs_same = deviation(q.r, mean(ref[0], ref[1]));
      rows.push_back(q);
      std::cerr << "  kt/kn = " << a << ": quasi-static " << q.wall << " s (" << q.steps
                << " steps, x and y), E/kn = " << q.r.e_pe << ", nu = " << q.r.nu_pe
                << "; against the static path on this sample: E " << q.vs_same.e_pe << ", nu "
                << q.vs_same.nu_pe << "\n";
    }
  }

  // Converged value: the static path's mean over the seeds at the largest size, per kt/kn.
  std::map<double, Readings> converged;
  nlohmann::json conv_json = nlohmann::json::object();
  for (const double a : kt_over_kn) {
    Readings sum;
    int count = 0;
    for (const Row& r : rows)
      if (r.path == "static" && r.a == a && r.n == largest) {
        sum.e_pe += r.r.e_pe;
        sum.nu_pe += r.r.nu_pe;
        sum.e_ps += r.r.e_ps;
        sum.nu_ps += r.r.nu_ps;
        ++count;
      }
    const double c = count ? 1.0 / count : 0.0;
    converged[a] = Readings{sum.e_pe * c, sum.nu_pe * c, sum.e_ps * c, sum.nu_ps * c};
    std::ostringstream key;
    key << a;
    conv_json[key.str()] = {{"E_over_kn_plane_strain", converged[a].e_pe},
                            {"nu_plane_strain", converged[a].nu_pe},
                            {"E_over_kn_plane_stress", converged[a].e_ps},
                            {"nu_plane_stress", converged[a].nu_ps},
                            {"samples", count}};
  }

  std::ostringstream csv;
  csv.precision(10);
  const std::string command =
      "ddem error-vs-runtime -o " + args.out + (args.quick ? " --quick" : "");
  csv << "# "
      << provenance(
             command,
             {{"packing", "make_random_packing, square cell periodic in x and y, scale_radii"},
              {"radii", {kRmin, kRmax}},
              {"porosity", kPorosity},
              {"sizes", sizes},
              {"seeds", seeds},
              {"target_sample", target ? nlohmann::json{{"n_particles", kTargetSize}, {"seed", 1}}
                                       : nlohmann::json(nullptr)},
              {"kt_over_kn", kt_over_kn},
              {"kn", kKn},
              {"rho_p", kRhoP},
              {"static", {{"moduli", "isotropic projection of the homogenised stiffness"},
                          {"wall_seconds", "fastest of repeats, whole path on a given sample"},
                          {"repeats", repeats}}},
              {"quasi_static",
               {{"options", "defaults: finite kinematics, strain 1e-4 in 3 increments, alpha 0.7, "
                            "safety 0.8, ramp 2 crossings, tolerance 1e-6, servo gain 0.5"},
                {"moduli", "mean of the uniaxial-stress tests along x and along y"},
                {"wall_seconds", "sum of the two runs"},
                {"seeds_at_largest_size", kQsSeedsAtLargest}}},
              {"errors", "err_E = E / E_converged - 1, err_nu = nu - nu_converged; converged = "
                         "mean of the static path over the seeds at the largest size"},
              {"converged", conv_json}})
             .dump()
      << "\n";
  csv << "n_particles,seed,path,kt_over_kn,wall_seconds,E_over_kn_plane_strain,nu_plane_strain,"
         "E_over_kn_plane_stress,nu_plane_stress,err_E_plane_strain,err_nu_plane_strain,"
         "err_E_plane_stress,err_nu_plane_stress,Z,porosity,dofs,steps,"
         "qs_vs_static_E_plane_strain,qs_vs_static_nu_plane_strain,qs_vs_static_E_plane_stress,"
         "qs_vs_static_nu_plane_stress\n";
  for (const Row& r : rows) {
    const Readings e = deviation(r.r, converged[r.a]);
    csv << r.n << "," << r.seed << "," << r.path << "," << r.a << "," << r.wall << ","
        << r.r.e_pe << "," << r.r.nu_pe << "," << r.r.e_ps << "," << r.r.nu_ps << "," << e.e_pe
        << "," << e.nu_pe << "," << e.e_ps << "," << e.nu_ps << "," << r.z << "," << r.porosity
        << "," << r.dofs << "," << r.steps << "," << r.vs_same.e_pe << "," << r.vs_same.nu_pe
        << "," << r.vs_same.e_ps << "," << r.vs_same.nu_ps << "\n";
  }
  std::filesystem::create_directories(args.out);
  const std::string path = args.out + "/error-vs-runtime.csv";
  write_text_file(path, csv.str());
  std::cout << "wrote " << path << "\n";
  return kExitOk;
}

CLI::App* add_error_vs_runtime(CLI::App& app, ErrorVsRuntimeArgs& args) {
  CLI::App* sub = app.add_subcommand(
      "error-vs-runtime",
      "Elastic constants: error against run time, static and quasi-static paths");
  sub->add_option("-o,--out", args.out, "Output folder")->capture_default_str();
  sub->add_flag("--quick", args.quick, "Small sizes and 2 seeds only (smoke test)");
  return sub;
}

}  // namespace ddem::cli
