// ddem stability [-o DIR]: the DDEM strain-coupling stability report (issue: DDEM). For each
// strain scheme, plane reading, kt/kn and nu_p, the largest stable kn/Ep found by bisection on a
// periodic hexagonal cell, beside the closed-form prediction; written to DIR/ddem-coupling.csv.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli/commands.hpp"
#include "experiment/strain_stability.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"

namespace ddem::cli {

int stability(const StabilityArgs& args) {
  const double kLo = 1e-3, kHi = 1e3;  // search range of kn/Ep
  std::ostringstream csv;
  csv.precision(8);
  const nlohmann::json prov = provenance(
      "ddem stability -o " + args.out,
      {{"cell", "periodic hexagonal 8x8"}, {"steps", args.steps}, {"dt_over_dt_cr", 0.8},
       {"perturbation", 1e-6}, {"stable_growth", kStableGrowth}, {"search", {kLo, kHi}}});
  csv << "# " << prov.dump() << "\n";
  csv << "scheme,plane,kt_over_kn,nu_p,largest_stable_kn_over_ep,capped,predicted_kn_over_ep,"
         "measured_over_predicted\n";
  int done = 0;
  const int total = 3 * 2 * 3 * 7;
  for (const StrainScheme scheme :
       {StrainScheme::lagged, StrainScheme::relaxed, StrainScheme::block_jacobi})
    for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
      for (const double a : {0.0, 0.5, 1.0})
        for (const double nu : {0.0, 0.1, 0.2, 0.3, 0.4, 0.45, 0.5}) {
          StrainStabilityCase c;
          c.scheme = scheme;
          c.plane = plane;
          c.kt_over_kn = a;
          c.nu_p = nu;
          c.steps = args.steps;
          const StabilityLimit lim = largest_stable_kn_over_ep(c, kLo, kHi);
          // lagged: the hexagonal closed form; relaxed with its default beta = 1/(1 + rho) and
          // block_jacobi: no limit (their iteration contracts for any kn/Ep).
          const double pred = scheme == StrainScheme::lagged
                                  ? lagged_critical_kn_over_ep(a, nu, plane)
                                  : std::numeric_limits<double>::infinity();
          csv << to_string(scheme) << "," << to_string(plane) << "," << a << "," << nu << ","
              << lim.largest_stable << "," << (lim.capped ? 1 : 0) << ","
              << (std::isfinite(pred) ? std::to_string(pred) : "inf") << ","
              << (std::isfinite(pred) ? lim.largest_stable / pred : NAN) << "\n";
          if (++done % 21 == 0) std::cerr << "ddem stability: " << done << " / " << total << "\n";
        }
  std::filesystem::create_directories(args.out);
  const std::string path = args.out + "/ddem-coupling.csv";
  write_text_file(path, csv.str());
  std::cout << "wrote " << path << "\n";
  return kExitOk;
}

CLI::App* add_stability(CLI::App& app, StabilityArgs& args) {
  CLI::App* sub = app.add_subcommand(
      "stability", "DDEM strain-coupling stability: largest stable kn/Ep per scheme");
  sub->add_option("-o,--out", args.out, "Output folder")->capture_default_str();
  sub->add_option("--steps", args.steps, "Steps per stability run")->capture_default_str();
  return sub;
}

}  // namespace ddem::cli
