// ddem wave-sweep SCENE.json --kt-over-kn LIST -o FILE.csv: the wave test of a scene repeated
// for several kt/kn (the seed paper's Fig. 2), one CSV row per kt/kn, estimator and receiver
// kind, beside the continuum prediction of the same sample.
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/scene_json.hpp"

namespace ddem::cli {

int wave_sweep(const WaveSweepArgs& args) {
  const SceneInput in = read_scene(args.scene);
  if (!in.wave) throw InputError(Problem{"/wave", "", "missing; wave-sweep needs a wave scene", args.scene});
  check_output_file(args.out, in.input_files);
  std::ostringstream csv;
  csv.precision(10);
  csv << "# " << provenance("ddem wave-sweep " + args.scene, {{"scene", in.resolved}, {"files", file_fingerprints(in.input_files)}}).dump()
      << "\n";
  csv << "kt_over_kn,estimator,receivers,c,stddev,n_pairs,c_predicted,c_kinematic,error,"
         "error_kinematic,bulk_density,E_plane_strain,nu_plane_strain,E_plane_stress,"
         "nu_plane_stress\n";
  for (const double a : args.kt_over_kn) {
    WaveTest t{in.scene, *in.wave};
    t.scene.material.kt = a * t.scene.material.kn;
    WaveResult w;
    try {
      w = run_wave(t);
    } catch (const InputError& e) {
      throw e.in_file(args.scene);
    }
    const WavePrediction& p = w.prediction;
    for (const WaveEstimate& e : w.estimates)
      csv << a << "," << to_string(e.estimator) << "," << (e.bands ? "bands" : "particles") << ","
          << e.velocity.mean << "," << e.velocity.stddev << "," << e.velocity.n_valid << ","
          << p.c << "," << p.c_kinematic << "," << e.error << "," << e.error_kinematic << ","
          << p.bulk_density << "," << p.readings.plane_strain.E << ","
          << p.readings.plane_strain.nu << "," << p.readings.plane_stress.E << ","
          << p.readings.plane_stress.nu << "\n";
    // Strip fits: receivers "strip_fit", stddev its standard error, n_pairs the bands used,
    // c_predicted the fit's local static prediction (error against it).
    for (const WaveStripFit& f : w.strip_fits)
      csv << a << "," << to_string(f.fit.estimator) << ",strip_fit," << f.fit.c << ","
          << f.fit.c_stderr << "," << f.fit.n_used << "," << f.c_local << "," << p.c_kinematic
          << "," << f.error << "," << f.fit.c / p.c_kinematic - 1 << "," << p.bulk_density << ","
          << p.readings.plane_strain.E << "," << p.readings.plane_strain.nu << ","
          << p.readings.plane_stress.E << "," << p.readings.plane_stress.nu << "\n";
    std::cerr << "ddem wave-sweep: kt/kn = " << a << ": predicted " << p.c << " m/s, peak-to-peak "
              << w.estimates.front().velocity.mean << " m/s\n";
  }
  write_text_file(args.out, csv.str());
  std::cout << "wrote " << args.out << "\n";
  return kExitOk;
}

CLI::App* add_wave_sweep(CLI::App& app, WaveSweepArgs& args) {
  CLI::App* sub = app.add_subcommand("wave-sweep", "A wave scene repeated over kt/kn (Fig. 2)");
  sub->add_option("scene", args.scene, "Wave scene file")->required();
  sub->add_option("--kt-over-kn", args.kt_over_kn, "kt/kn values")->delimiter(',')->required();
  sub->add_option("-o,--out", args.out, "CSV file")->required();
  return sub;
}

}  // namespace ddem::cli
