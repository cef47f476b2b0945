#include "calibrate/missing_points.hpp"

namespace ddem {

StudySpec missing_points_study(const Table& like, double porosity,
                               const std::optional<CustomFamily>& custom) {
  const PackingFamily f = packing_family(like);
  StudySpec s;
  s.experiment = ExperimentKind::elastic;
  s.sample.kind = SampleTemplate::Kind::random_cell;
  s.sample.rmin = custom ? custom->rmin : f.rmin;
  s.sample.rmax = custom ? custom->rmax : f.rmax;
  s.sample.bond_tolerance_rmin = custom ? custom->bond_tolerance_rmin : f.bond_tolerance_rmin;
  s.sample.n_particles = custom ? custom->n_particles : f.n_particles;
  s.sample.porosity = porosity;
  s.realisations = custom ? custom->realisations : f.realisations;
  for (const auto& [k, v] : like.family) {
    if (k == "kn") s.kn = std::stod(v);
    if (k == "rho_p") s.rho_p = std::stod(v);
    if (k == "plane") s.micro.plane = parse_plane(v).value_or(Plane::plane_strain);
    if (k == "particle_area") s.micro.particle_area = parse_particle_area(v).value_or(ParticleArea::particle);
  }
  // Porosity as an axis of one value, so the table records it (its rows' coordinates).
  s.axes.push_back({"porosity", {porosity}});
  // The micro axes of the table with their node values.
  for (const auto& name : like.axes) {
    if (name == "porosity") continue;
    StudyAxis a{name, {}};
    for (const auto& row : like.rows)
      for (const auto& c : row.coords)
        if (c.axis == name) {
          bool seen = false;
          for (const auto& v : a.values) seen = seen || v == c.value;
          if (!seen) a.values.push_back(c.value);
        }
    s.axes.push_back(a);
  }
  return s;
}

double study_work(const StudySpec& spec) {
  double points = static_cast<double>(spec.realisations);
  for (const auto& a : spec.axes) points *= static_cast<double>(a.values.size());
  return points * static_cast<double>(spec.sample.n_particles);
}

}  // namespace ddem
