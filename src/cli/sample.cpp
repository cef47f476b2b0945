// ddem sample SCENE.json -o FILE: builds the scene's sample (read, generated, tiled) and writes
// it as a sample file with its statistics (porosity, bulk density, Z, particles with < 2 bonds).
#include <chrono>
#include <iostream>

#include "cli/commands.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"
#include "io/progress.hpp"
#include "io/scene_json.hpp"

namespace ddem::cli {

int sample(const SampleArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const SceneInput in = read_scene(args.scene, late_progress("ddem sample"));
  if (!args.out.empty()) check_output_file(args.out, fingerprint_paths(in.files));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Sample& s = in.scene.sample;
  const SampleStats st = compute_stats(s);
  const double rho_p = in.scene.material.rho_p;
  std::cout << args.scene << ": " << s.origin << "\n"
            << "  particles " << st.n_particles << ", bonds " << st.n_bonds << ", box "
            << s.box.lx() << " x " << s.box.ly() << " m (periodic x " << s.box.periodic_x
            << ", y " << s.box.periodic_y << ")\n"
            << "  porosity " << st.porosity << ", bulk density " << st.bulk_density(rho_p)
            << " kg/m^3 (rho_p " << rho_p << "), Z " << st.mean_coordination << "\n"
            << "  overlap h0 / r_min: mean " << st.mean_overlap_rel << ", max "
            << st.max_overlap_rel << "\n"
            << "  particles with fewer than 2 bonds: " << st.under_two_bonds.size();
  for (std::size_t k = 0; k < st.under_two_bonds.size() && k < 20; ++k)
    std::cout << (k ? ", " : " (") << st.under_two_bonds[k];
  std::cout << (st.under_two_bonds.empty() ? "" : st.under_two_bonds.size() > 20 ? ", ...)" : ")")
            << "\n  built in " << seconds << " s\n";
  if (!args.out.empty()) {
    write_sample_json(s, args.out,
                      {{"provenance", provenance("ddem sample " + args.scene, {{"sample", in.resolved["sample"]}, {"files", in.files}})},
                       {"rho_particle", rho_p}});
    std::cout << "  written to " << args.out << "\n";
  }
  return kExitOk;
}

CLI::App* add_sample(CLI::App& app, SampleArgs& args) {
  CLI::App* sub =
      app.add_subcommand("sample", "Build a scene's sample and report its statistics");
  sub->add_option("scene", args.scene, "Scene file (its \"sample\" is built)")->required();
  sub->add_option("-o,--out", args.out, "Write the sample file (format of seed682.json)");
  return sub;
}

}  // namespace ddem::cli
