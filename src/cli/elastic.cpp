// ddem elastic SCENE.json [-o FILE]: the elastic constants of a scene's sample and material.
// Doubly periodic samples: static periodic homogenisation (full 2D stiffness, isotropy, E and nu
// in both plane readings, and the kinematic estimate). Strips walled in x, periodic in y: the
// strip's own moduli from prescribed end layers (as for a wave sample).
#include <iostream>

#include "cli/commands.hpp"
#include "experiment/elastic_constants.hpp"
#include "io/json_file.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/progress.hpp"
#include "io/scene_json.hpp"

namespace ddem::cli {
namespace {

nlohmann::json readings_json(const PlaneReadings& r) {
  return {{"plane_strain", {{"E", r.plane_strain.E}, {"nu", r.plane_strain.nu}}},
          {"plane_stress", {{"E", r.plane_stress.E}, {"nu", r.plane_stress.nu}}}};
}
nlohmann::json moduli_json(const ElasticModuli& m, double kn) {
  return {{"C11", m.c11}, {"C22", m.c22}, {"C12", m.c12}, {"C66", m.c66}, {"C16", m.c16},
          {"C26", m.c26}, {"K", m.bulk},   {"mu", m.shear}, {"anisotropy", m.anisotropy},
          {"isotropic", readings_json(m.isotropic)},
          {"E_over_kn", {{"plane_strain", m.isotropic.plane_strain.E / kn},
                         {"plane_stress", m.isotropic.plane_stress.E / kn}}}};
}
void print_readings(const char* what, const PlaneReadings& r, double kn) {
  std::cout << "  " << what << ": plane_strain E " << r.plane_strain.E << " Pa (E/kn "
            << r.plane_strain.E / kn << "), nu " << r.plane_strain.nu << "; plane_stress E "
            << r.plane_stress.E << " Pa (E/kn " << r.plane_stress.E / kn << "), nu "
            << r.plane_stress.nu << "\n";
}

}  // namespace

int elastic(const ElasticArgs& args) {
  const SceneInput in = read_scene(args.scene, late_progress("ddem elastic: sample"));
  if (!args.out.empty()) check_output_file(args.out, fingerprint_paths(in.files));
  const Sample& s = in.scene.sample;
  const Material& m = in.scene.material;
  nlohmann::json out;
  std::cout << "ddem elastic " << args.scene << ": " << s.size() << " particles, "
            << s.bonds.size() << " bonds\n";
  if (s.box.periodic_x && s.box.periodic_y) {
    const ElasticConstants ec = elastic_constants(s, m);
    const ElasticModuli& h = ec.homogenised;
    std::cout << "  static periodic homogenisation (" << ec.wall_seconds << " s): C11 " << h.c11
              << ", C22 " << h.c22 << ", C12 " << h.c12 << ", C66 " << h.c66 << ", C16 "
              << h.c16 << ", C26 " << h.c26 << " Pa; anisotropy " << h.anisotropy << "\n";
    print_readings("homogenised", h.isotropic, m.kn);
    print_readings("kinematic (upper bound)", ec.kinematic.isotropic, m.kn);
    std::cout << "  porosity " << ec.porosity << ", bulk density " << ec.bulk_density
              << " kg/m^3, Z " << ec.mean_coordination << " (load-bearing "
              << ec.mean_coordination_active << "), removed: "
              << ec.modes.dangling_particles.size() << " dangling, "
              << ec.modes.isolated_particles.size() << " isolated\n";
    out = {{"method", "static_periodic_homogenisation"},
           {"homogenised", moduli_json(h, m.kn)},
           {"kinematic", moduli_json(ec.kinematic, m.kn)},
           {"porosity", ec.porosity},
           {"bulk_density", ec.bulk_density},
           {"mean_coordination", ec.mean_coordination},
           {"mean_coordination_active", ec.mean_coordination_active},
           {"removed_dangling", ec.modes.dangling_particles.size()},
           {"removed_isolated", ec.modes.isolated_particles.size()},
           {"wall_seconds", ec.wall_seconds}};
  } else {
    const StripModuli sm = strip_moduli(s, m);
    std::cout << "  strip between prescribed end layers (" << sm.wall_seconds << " s): C11 "
              << sm.c11 << ", C66 " << sm.c66 << ", C12 " << sm.c12 << " Pa\n";
    print_readings("isotropic from C11, C66", sm.isotropic, m.kn);
    out = {{"method", "strip_end_layers"},   {"C11", sm.c11}, {"C66", sm.c66}, {"C12", sm.c12},
           {"isotropic", readings_json(sm.isotropic)}, {"wall_seconds", sm.wall_seconds}};
  }
  if (!args.out.empty()) {
    out["scene"] = in.resolved;
    out["provenance"] = provenance("ddem elastic " + args.scene, {{"files", in.files}});
    write_json_file(args.out, out);
  }
  return kExitOk;
}

CLI::App* add_elastic(CLI::App& app, ElasticArgs& args) {
  CLI::App* sub = app.add_subcommand("elastic", "Elastic constants of a scene's sample");
  sub->add_option("scene", args.scene, "Scene file (its sample and material are used)")->required();
  sub->add_option("-o,--out", args.out, "Also write the result as JSON to this file");
  return sub;
}

}  // namespace ddem::cli
