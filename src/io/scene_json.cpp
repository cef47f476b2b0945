#include "io/scene_json.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "io/json_schema.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"

namespace ddem {


namespace {

using nlohmann::json;

CellGradient gradient_of(const json& g) {
  return {g[0].get<double>(), g[1].get<double>(), g[2].get<double>(), g[3].get<double>()};
}

Field field_of(const json& f, const Sample& sample) {
  if (f.contains("pulse")) {
    const json& p = f["pulse"];
    CosinePulse c;
    c.component = *parse_axis(p["component"].get<std::string>());
    c.amplitude = p["amplitude"];
    c.wavelength = p["wavelength"];
    c.x_start = p.contains("x_start") ? p["x_start"].get<double>() : sample.box.xlo;
    return c;
  }
  if (f.contains("affine")) {
    const json& a = f["affine"];
    return AffineField{gradient_of(a["gradient"]), a["origin"][0], a["origin"][1]};
  }
  if (f.contains("uniform")) return UniformField{f["uniform"][0], f["uniform"][1]};
  const json& r = f["random"];
  return RandomField{r["amplitude"], r["seed"].get<std::uint64_t>()};
}

}  // namespace

SceneInput read_scene(const std::string& path, const ProgressLine& progress) {
  SceneInput in;
  json print;
  const json raw = read_json_file(path, &print);
  in.files.push_back(std::move(print));
  in.path = path;
  in.resolved = validated(raw, "scene", path);
  const json& j = in.resolved;

  // Semantic rules the schema cannot state.
  // (rmax >= rmin of a random sample is the packing's own rule: make_sample reports it.)
  std::vector<Problem> problems;
  if (j["boundary"].contains("cell_motion")) {
    const json& cm = j["boundary"]["cell_motion"];
    if (cm["times"].size() != cm["gradients"].size())
      problems.push_back({"/boundary/cell_motion/gradients", "",
                          "must have one entry per time (" + std::to_string(cm["times"].size()) + ")"});
    for (std::size_t k = 1; k < cm["times"].size(); ++k)
      if (!(cm["times"][k].get<double>() > cm["times"][k - 1].get<double>()))
        problems.push_back({"/boundary/cell_motion/times/" + std::to_string(k), format_number(cm["times"][k]),
                            "times must increase"});
  }
  // A DDEM particle modulus given as ep: its ratio kn / ep is bounded as kn_over_ep is.
  if (j["material"].contains("ep")) {
    const double limit = schema("scene")["$defs"]["material"]["properties"]["kn_over_ep"]["maximum"];
    const double ratio = j["material"]["kn"].get<double>() / j["material"]["ep"].get<double>();
    if (!(ratio <= limit))
      problems.push_back({"/material/ep", format_number(j["material"]["ep"].get<double>()),
                          "kn / ep = " + format_number(ratio) + ": must be <= " + format_number(limit) +
                              ", the limit of material.kn_over_ep"});
  }
  if (!problems.empty()) throw InputError(problems).in_file(path);

  const std::string dir = std::filesystem::path(path).parent_path().string();
  Scene& sc = in.scene;
  in.sample_spec = read_sample_spec(j["sample"], path, dir.empty() ? "." : dir, in.files);
  sc.sample = build_sample(in.sample_spec, path, "/sample", progress);

  const json& m = j["material"];
  {
    // Absolute values where the scene gives them; ratios through the one conversion
    // (physics/material.hpp: to_material).
    Material base;
    base.thickness = m["thickness"];
    base.kinematics = *parse_kinematics(m["kinematics"].get<std::string>());
    MicroParameters micro;
    micro.plane = *parse_plane(m["plane"].get<std::string>());
    const double kn = m["kn"];
    micro.kt_over_kn = m.contains("kt_over_kn") ? m["kt_over_kn"].get<double>() : 0.0;
    const bool ddem = *parse_model(m["model"].get<std::string>()) == Model::ddem;
    if (ddem) {
      micro.kn_over_ep = m.contains("kn_over_ep") ? m["kn_over_ep"].get<double>()
                                                  : kn / m["ep"].get<double>();
      micro.nu_p = m["nu_p"];
      micro.particle_area = *parse_particle_area(m["particle_area"].get<std::string>());
      base.strain_scheme = *parse_strain_scheme(m["strain_scheme"].get<std::string>());
      if (m.contains("relaxation")) base.relaxation = m["relaxation"].get<double>();
    }
    sc.material = to_material(micro, kn, m["rho_p"], base);
    if (m.contains("kt")) sc.material.kt = m["kt"];
    if (ddem && m.contains("ep")) sc.material.ep = m["ep"];
  }

  const json& b = j["boundary"];
  for (const auto& e : b["fixed_edges"]) sc.fixed_edges.push_back(*parse_edge(e.get<std::string>()));
  double rmin = INFINITY;
  for (const double r : sc.sample.r) rmin = std::min(rmin, r);
  sc.edge_tolerance = b["edge_tolerance_rmin"].get<double>() * rmin;
  if (b.contains("cell_motion")) {
    const json& cm = b["cell_motion"];
    for (std::size_t k = 0; k < cm["times"].size(); ++k) {
      sc.cell_motion.times.push_back(cm["times"][k]);
      sc.cell_motion.gradients.push_back(gradient_of(cm["gradients"][k]));
    }
  }
  if (b.contains("velocity_pulse")) {
    const json& vp = b["velocity_pulse"];
    sc.velocity_pulse = VelocityPulse{*parse_edge(vp["edge"].get<std::string>()),
                                      *parse_axis(vp["component"].get<std::string>()),
                                      vp["amplitude"].get<double>(), vp["duration"].get<double>()};
  }
  sc.local_damping = j["damping"]["local"];

  for (const auto& f : j["initial"]["displacement"]) sc.initial_displacement.push_back(field_of(f, sc.sample));
  for (const auto& f : j["initial"]["velocity"]) sc.initial_velocity.push_back(field_of(f, sc.sample));

  const json& t = j["time"];
  if (t.contains("duration")) sc.duration = t["duration"].get<double>();
  if (t.contains("steps")) sc.steps = t["steps"].get<std::int64_t>();
  if (t.contains("dt")) sc.dt = t["dt"].get<double>();
  sc.safety = t["safety"];
  sc.threads = t["threads"];

  const json& p = j["probes"];
  for (const auto& id : p["particles"]) sc.probes.push_back(Probe{id.get<std::int32_t>(), {}});
  for (const auto& pt : p["near"])
    sc.probes.push_back(Probe{{}, std::make_pair(pt[0].get<double>(), pt[1].get<double>())});
  sc.probe_every = p["every"];

  if (j.contains("wave")) {
    const json& w = j["wave"];
    WaveReceivers rc;
    rc.n_pairs = w["pairs"].get<std::size_t>();
    rc.seed = w["seed"].get<std::uint64_t>();
    if (w.contains("x_min")) rc.x_min = w["x_min"].get<double>();
    if (w.contains("x_max")) rc.x_max = w["x_max"].get<double>();
    if (w.contains("min_separation")) rc.min_separation = w["min_separation"].get<double>();
    rc.band_half_width_rmax = w["band_half_width_rmax"];
    in.wave = rc;
  }

  const json& o = j["outputs"];
  for (const auto& st : o["snapshots"]) sc.snapshot_times.push_back(st);
  sc.energy_every = o["energy_every"];
  return in;
}

json summary_json(const SceneResult& r) {
  auto energy_json = [](const Energies& e) {
    return json{{"kinetic", e.kinetic},       {"rotational", e.rotational},
                {"normal", e.normal},         {"tangential", e.tangential},
                {"particle", e.particle},     {"total", e.total()}};
  };
  json s = {
      {"steps", r.steps},
      {"dt", r.dt},
      {"dt_cr", r.critical.dt_cr},
      {"dt_over_dt_cr", r.dt / r.critical.dt_cr},
      {"critical_step",
       {{"method", r.critical.method},
        {"omega_max", r.critical.omega_max},
        {"omega_bound", r.critical.omega_bound},
        {"iterations", r.critical.iterations},
        {"converged", r.critical.converged},
        {"dt_cr_dem", r.critical.dt_cr_dem}}},
      {"simulated_time", static_cast<double>(r.steps) * r.dt},
      {"kernel", r.kernel},
      {"sample",
       {{"n_particles", r.stats.n_particles},
        {"n_bonds", r.stats.n_bonds},
        {"porosity", r.stats.porosity},
        {"bulk_density", r.bulk_density},
        {"mean_coordination", r.stats.mean_coordination},
        {"under_two_bonds", r.stats.under_two_bonds.size()}}},
      {"wall_seconds", r.wall_seconds},
      {"particle_steps_per_second", r.particle_steps_per_second},
      {"bytes_per_particle", r.bytes_per_particle},
      {"snapshot_times", r.snapshot_times},
  };
  if (r.initial_energy) s["energy_initial"] = energy_json(*r.initial_energy);
  if (r.final_energy) s["energy_final"] = energy_json(*r.final_energy);
  if (!r.energy.empty()) {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& e : r.energy) {
      lo = std::min(lo, e.energies.total());
      hi = std::max(hi, e.energies.total());
    }
    s["energy_total_range"] = {lo, hi};
  }
  if (r.initial_invariant && r.final_invariant) {
    s["leapfrog_invariant"] = {
        {"initial", *r.initial_invariant},
        {"final", *r.final_invariant},
        {"relative_change", (*r.final_invariant - *r.initial_invariant) / *r.initial_invariant},
        {"conserved", r.invariant_not_conserved.empty()},
        {"not_conserved_because", r.invariant_not_conserved}};
    s["energy_note"] =
        "leapfrog_invariant is the energy the central-difference scheme conserves (undamped, "
        "undriven, DEM or equilibrated DDEM; linear regime: to round-off); energy_initial/energy_final/energy_total_range are "
        "full-step energies, which oscillate below it by dt^2/8 sum |f|^2/m: a dip there is not "
        "a loss";
  }
  return s;
}

json wave_json(const WaveResult& w) {
  const WavePrediction& p = w.prediction;
  json estimates = json::array();
  for (const WaveEstimate& e : w.estimates) {
    json pairs = json::array();
    for (const VelocityEstimate& v : e.velocity.pairs)
      pairs.push_back({{"valid", v.valid}, {"c", v.c}, {"tau", v.tau}, {"distance", v.distance},
                       {"reason", v.reason}});
    estimates.push_back({{"estimator", to_string(e.estimator)},
                         {"receivers", e.bands ? "bands" : "particles"},
                         {"c", e.velocity.mean},
                         {"stddev", e.velocity.stddev},
                         {"n_valid", e.velocity.n_valid},
                         {"error", e.error},
                         {"error_whole", e.error_whole},
                         {"error_kinematic", e.error_kinematic},
                         {"pairs", pairs}});
  }
  json pairs = json::array();
  for (std::size_t k = 0; k < w.pairs.pairs.size(); ++k) {
    const ReceiverPair& rp = w.pairs.pairs[k];
    json pj = {{"x_a", rp.x_a}, {"y_a", rp.y_a}, {"x_b", rp.x_b}, {"y_b", rp.y_b},
               {"band_particles_a", w.bands[2 * k].size()},
               {"band_particles_b", w.bands[2 * k + 1].size()}};
    if (k < p.pairs.size())
      pj["prediction"] = {{"c", p.pairs[k].c}, {"modulus", p.pairs[k].modulus},
                          {"bulk_density", p.pairs[k].bulk_density}};
    pairs.push_back(pj);
  }
  json fits = json::array();
  for (const WaveStripFit& f : w.strip_fits)
    fits.push_back({{"estimator", to_string(f.fit.estimator)},
                    {"receivers", "bands"},
                    {"valid", f.fit.valid},
                    {"c", f.fit.c},
                    {"c_stderr", f.fit.c_stderr},
                    {"n_used", f.fit.n_used},
                    {"residual_rms", f.fit.residual_rms},
                    {"error", f.error},
                    {"error_whole", f.error_whole},
                    {"c_local", f.c_local},
                    {"prediction_end_to_end",
                     {{"x_a", f.region.x_a}, {"x_b", f.region.x_b}, {"c", f.region.c},
                      {"modulus", f.region.modulus}, {"bulk_density", f.region.bulk_density}}},
                    {"reason", f.fit.reason}});
  return {{"wave", p.component == Axis::y ? "shear" : "longitudinal"},
          {"prediction",
           {{"c", p.c},
            {"modulus", p.modulus},
            {"modulus_name", p.component == Axis::y ? "C66" : "C11"},
            {"bulk_density", p.bulk_density},
            {"c_kinematic", p.c_kinematic},
            {"c_eq1_with_plane_stress_E_nu", p.c_eq1_plane_stress},
            {"plane_strain", {{"E", p.readings.plane_strain.E}, {"nu", p.readings.plane_strain.nu}}},
            {"plane_stress", {{"E", p.readings.plane_stress.E}, {"nu", p.readings.plane_stress.nu}}},
            {"interior_bulk_density", p.interior_density},
            {"source", "strip between prescribed end layers (static)"},
            {"local",
             "per receiver pair (receiver_pairs[].prediction): the sub-strip between the pair's "
             "bands and the density of the slab between them; estimates[].error is against it, "
             "error_whole against the whole strip"}}},
          {"estimates", estimates},
          {"strip_fits", fits},
          {"strip_fit_x", w.strip_fit_x},
          {"receiver_pairs", pairs},
          {"duration", w.duration}};
}

std::string probes_csv(const ProbeHistory& h) {
  std::ostringstream o;
  o.precision(12);
  o << "t";
  for (const auto p : h.particles)
    for (const auto& q : h.quantities) o << ",p" << p << "_" << q;
  o << "\n";
  const std::size_t row = h.particles.size() * h.quantities.size();
  for (std::size_t t = 0; t < h.time.size(); ++t) {
    o << h.time[t];
    for (std::size_t k = 0; k < row; ++k) o << "," << h.values[t * row + k];
    o << "\n";
  }
  return o.str();
}

std::string energy_csv(const std::vector<EnergySample>& energy) {
  std::ostringstream o;
  o.precision(15);
  o << "t,kinetic,rotational,normal,tangential,particle,total,leapfrog_invariant\n";
  for (const auto& e : energy)
    o << e.time << "," << e.energies.kinetic << "," << e.energies.rotational << ","
      << e.energies.normal << "," << e.energies.tangential << "," << e.energies.particle << ","
      << e.energies.total() << "," << e.leapfrog_invariant << "\n";
  return o.str();
}

}  // namespace ddem
