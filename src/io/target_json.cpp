#include "io/target_json.hpp"

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "io/json_schema.hpp"
#include "io/scene_json.hpp"

namespace ddem {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

KnownParameter known_of(const json& j) {
  KnownParameter k;
  if (j.is_number()) {
    k.fixed = j.get<double>();
    return k;
  }
  if (j.contains("value")) k.fixed = j["value"].get<double>();
  if (j.contains("min")) k.min = j["min"].get<double>();
  if (j.contains("max")) k.max = j["max"].get<double>();
  return k;
}

json candidate_json(const Candidate& c, Model model) {
  json j = {{"model", std::string(to_string(model))},
            {"kn", c.kn},
            {"kt", c.kt},
            {"kt_over_kn", c.micro.kt_over_kn},
            {"misfit", c.misfit},
            {"max_normalised_residual", number_or_null(c.max_residual)}};
  if (model == Model::ddem) {
    j["kn_over_ep"] = c.micro.kn_over_ep;
    j["Ep"] = c.ep;
    j["nu_p"] = c.micro.nu_p;
  }
  return j;
}

json stages_json(const std::vector<NloptStage>& stages) {
  json a = json::array();
  for (const auto& s : stages)
    a.push_back({{"algorithm", s.algorithm},
                 {"result", s.result},
                 {"evaluations", s.evaluations},
                 {"misfit", number_or_null(s.misfit)}});
  return a;
}

json attempts_json(const CalibrationResult& r) {
  json a = json::array();
  for (const auto& at : r.attempts) {
    json reach = json::array();
    for (const auto& rr : at.reachable)
      reach.push_back({{"quantity", rr.quantity}, {"target", rr.target}, {"min", rr.min}, {"max", rr.max}});
    a.push_back({{"model", std::string(to_string(at.model))},
                 {"table", at.table},
                 {"reaches_target", at.feasible},
                 {"best", candidate_json(at.best, at.model)},
                 {"reachable", reach},
                 {"nlopt", stages_json(at.stages)}});
  }
  return a;
}

json residuals_json(const CalibrationResult& r) {
  json a = json::array();
  for (const auto& x : r.residuals)
    a.push_back({{"quantity", x.quantity},
                 {"unit", x.unit},
                 {"target", x.target},
                 {"predicted", x.predicted},
                 {"residual", x.predicted - x.target},
                 {"tolerance", x.tolerance}});
  return a;
}

}  // namespace

TargetInput target_from_json(const json& raw, const std::string& file) {
  TargetInput in;
  in.path = file;
  in.resolved = validated(raw, "target", file);
  const json& j = in.resolved;
  CalibrationTarget& t = in.target;
  t.name = file;
  t.model = *parse_model_choice(j["model"].get<std::string>());
  t.plane = *parse_plane(j["plane"].get<std::string>());
  auto value = [&](const char* key) -> std::optional<TargetValue> {
    if (!j.contains(key)) return std::nullopt;
    return TargetValue{j[key].get<double>(), j[std::string(key) + "_tolerance"].get<double>()};
  };
  t.E = value("E");
  t.nu = value("nu");
  t.c_l = value("c_l");
  t.c_s = value("c_s");
  if (j["density"].contains("bulk")) t.bulk_density = j["density"]["bulk"].get<double>();
  if (j["density"].contains("particle")) t.particle_density = j["density"]["particle"].get<double>();
  t.porosity = j["porosity"];
  if (j.contains("sample") && j["sample"].contains("file")) {
    fs::path f = j["sample"]["file"].get<std::string>();
    if (f.is_relative()) f = fs::absolute(fs::path(file).parent_path() / f);
    t.sample_file = f.lexically_normal().string();
    read_referenced(file, "/sample/file", j["sample"]["file"], t.sample_file,
                    [&] { require_regular_file(t.sample_file, "a sample JSON file"); });
  } else if (j.contains("sample")) {
    const json& c = j["sample"]["random_cell"];
    CustomFamily f;
    f.rmin = c["rmin"];
    f.rmax = c["rmax"];
    f.bond_tolerance_rmin = c["bond_tolerance_rmin"];
    f.n_particles = c["n_particles"];
    f.realisations = c["realisations"];
    t.custom_family = f;
  }
  const json& k = j["known"];
  if (k.contains("kt_over_kn")) t.kt_over_kn = known_of(k["kt_over_kn"]);
  if (k.contains("kn_over_ep")) t.kn_over_ep = known_of(k["kn_over_ep"]);
  if (k.contains("Ep")) t.ep = known_of(k["Ep"]);
  if (k.contains("nu_p")) t.nu_p = known_of(k["nu_p"]);
  const json& v = j["verification"];
  VerificationSettings& vs = t.verification;
  vs.enabled = v["enabled"];
  vs.n_particles = v["n_particles"];
  vs.realisations = v["realisations"];
  vs.first_seed = v["first_seed"].get<std::uint64_t>();
  vs.waves = v["waves"];
  vs.wavelength_over_diameter = v["wavelength_over_diameter"];
  vs.length_over_wavelength = v["length_over_wavelength"];
  vs.height_over_wavelength = v["height_over_wavelength"];
  vs.wave_tolerance = v["wave_tolerance"];

  std::vector<Problem> problems = check_target(t);
  if (t.custom_family && t.custom_family->rmax < t.custom_family->rmin)
    problems.push_back({"/sample/random_cell/rmax", format_number(t.custom_family->rmax),
                        "must be >= rmin = " + format_number(t.custom_family->rmin)});
  if (!problems.empty()) throw InputError(problems).in_file(file);
  return in;
}

TargetInput read_target(const std::string& path) {
  json print;
  const json doc = read_json_file(path, &print);
  TargetInput in = target_from_json(doc, path);
  in.file = std::move(print);
  return in;
}

json calibrated_json(const TargetInput& in, const CalibrationResult& r, const Verification* v,
                     const json& provenance) {
  const Candidate& c = r.answer;
  const bool ddem = r.model == Model::ddem;
  json micro = {
      {"model", std::string(to_string(r.model))},
      {"kn", {{"value", c.kn}, {"unit", "Pa"}, {"rel_uncertainty", r.uncertainty.kn_rel}}},
      {"kt", {{"value", c.kt}, {"unit", "Pa"}}},
      {"kt_over_kn", {{"value", c.micro.kt_over_kn}, {"unit", "1"}, {"uncertainty", r.uncertainty.kt_over_kn}}},
      {"rho_p", {{"value", r.rho_p}, {"unit", "kg/m^3"}}},
  };
  if (ddem) {
    micro["Ep"] = {{"value", c.ep}, {"unit", "Pa"}, {"rel_uncertainty", r.uncertainty.ep_rel}};
    micro["kn_over_ep"] = {{"value", c.micro.kn_over_ep}, {"unit", "1"}, {"uncertainty", r.uncertainty.kn_over_ep}};
    micro["nu_p"] = {{"value", c.micro.nu_p}, {"unit", "1"}, {"uncertainty", r.uncertainty.nu_p},
                     {"plane", std::string(to_string(c.micro.plane))}};
    micro["particle_area"] = std::string(to_string(c.micro.particle_area));
  }
  json fam = json::array();
  for (const auto& m : r.family) fam.push_back(candidate_json(m, r.model));
  json j = {
      {"ddem_calibration", 1},
      {"model", std::string(to_string(r.model))},
      {"micro", micro},
      {"porosity", r.porosity},
      {"bulk_density", {{"value", r.rho}, {"unit", "kg/m^3"}}},
      {"predicted",
       {{"plane_strain", {{"E", r.predicted.E_plane_strain}, {"nu", r.predicted.nu_plane_strain}}},
        {"plane_stress", {{"E", r.predicted.E_plane_stress}, {"nu", r.predicted.nu_plane_stress}}},
        {"c_l", r.predicted.c_l},
        {"c_s", r.predicted.c_s},
        {"units", "E in Pa, c_l and c_s in m/s (continuum, from the table at the answer)"}}},
      {"residuals", residuals_json(r)},
      {"uncertainty",
       {{"kt_over_kn", r.uncertainty.kt_over_kn},
        {"kn_over_ep", r.uncertainty.kn_over_ep},
        {"nu_p", r.uncertainty.nu_p},
        {"kn_rel", r.uncertainty.kn_rel},
        {"Ep_rel", r.uncertainty.ep_rel},
        {"ill_posed", r.uncertainty.ill_posed},
        {"tolerance_band",
         {{"kt_over_kn", r.uncertainty.tolerance_band.kt_over_kn},
          {"kn_over_ep", r.uncertainty.tolerance_band.kn_over_ep},
          {"nu_p", r.uncertainty.tolerance_band.nu_p},
          {"kn_rel", r.uncertainty.tolerance_band.kn_rel},
          {"Ep_rel", r.uncertainty.tolerance_band.ep_rel},
          {"note", "how far each parameter may move while the target is reached within its tolerances"}}},
        {"note", r.uncertainty.note}}},
      {"free_axes", r.free_axes},
      {"under_determined", r.under_determined},
      {"family", fam},
      {"pick_rule", r.pick_rule},
      {"nlopt", stages_json(r.stages)},
      {"attempts", attempts_json(r)},
      {"table", r.table},
      {"target", in.resolved},
      {"provenance", provenance}};
  if (!v) {
    j["verification"] = nullptr;
  } else {
    const StaticCheck& s = v->static_check;
    json waves = json::array();
    for (const auto& w : v->waves)
      waves.push_back({{"kind", w.kind},
                       {"ok", w.ok},
                       {"failure", w.failure},
                       {"measured", number_or_null(w.measured)},
                       {"strip_prediction", number_or_null(w.strip_prediction)},
                       {"calibrated_continuum", w.calibrated},
                       {"target", w.target > 0 ? json(w.target) : json(nullptr)},
                       {"error_vs_calibrated", number_or_null(w.error_calibrated)},
                       {"error_vs_strip", number_or_null(w.error_strip)},
                       {"error_vs_target", number_or_null(w.error_target)},
                       {"tolerance", w.tolerance},
                       {"pass", w.pass},
                       {"particles", w.particles},
                       {"wavelength_over_diameter", number_or_null(w.wavelength_over_diameter)},
                       {"seconds", w.seconds}});
    j["verification"] = {
        {"static",
         {{"realisations", s.realisations},
          {"failed", s.failed},
          {"n_particles", s.n_particles},
          {"reading", std::string(to_string(in.target.plane))},
          {"E", number_or_null(s.E)},
          {"E_sd", number_or_null(s.E_sd)},
          {"nu", number_or_null(s.nu)},
          {"nu_sd", number_or_null(s.nu_sd)},
          {"E_error", number_or_null(s.E_error)},
          {"nu_error", number_or_null(s.nu_error)},
          {"c_l", number_or_null(s.c_l)},
          {"c_s", number_or_null(s.c_s)},
          {"pass", s.pass},
          {"seconds", s.seconds}}},
        {"waves", waves},
        {"pass", v->pass},
        {"verdict", v->verdict},
        {"seconds", v->seconds}};
  }
  return j;
}

json infeasible_json(const TargetInput& in, const CalibrationResult& r, const json& provenance) {
  return {{"ddem_calibration", 1},
          {"feasible", false},
          {"best_fit", candidate_json(r.answer, r.model)},
          {"residuals", residuals_json(r)},
          {"attempts", attempts_json(r)},
          {"suggestions", r.suggestions},
          {"target", in.resolved},
          {"provenance", provenance}};
}

json calibrated_scene_json(const TargetInput& in, const CalibrationResult& r, const PackingFamily& f) {
  const double L = 20 * mean_diameter(f.rmin, f.rmax);
  const double lx = 3 * L, ly = L;
  json material = {{"model", std::string(to_string(r.model))},
                   {"kn", r.answer.kn},
                   {"kt_over_kn", r.answer.micro.kt_over_kn},
                   {"rho_p", r.rho_p},
                   {"plane", std::string(to_string(in.target.plane))}};
  if (r.model == Model::ddem) {
    material["kn_over_ep"] = r.answer.micro.kn_over_ep;
    material["nu_p"] = r.answer.micro.nu_p;
    // The particles' nu_p is read in the table's plane; the scene's plane is that of the
    // material, so the scene uses the table's (they agree for the shipped tables).
    material["plane"] = std::string(to_string(r.answer.micro.plane));
    material["particle_area"] = std::string(to_string(r.answer.micro.particle_area));
    // The energy-conserving scheme: a wave test with the dissipative default (block_jacobi)
    // reads the first arrivals several % fast (issue 11's measurements).
    material["strain_scheme"] = std::string(to_string(StrainScheme::equilibrated));
  }
  const double duration = 1.2 * lx / r.predicted.c_s;
  return {{"description", "Calibrated material of " + in.path + " (ddem calibrate): the seed's shear-pulse test "
                          "on a fresh random strip (periodic in y, right edge fixed) at porosity " +
                          std::to_string(r.porosity) + ". Run: ddem run scene.json -o DIR"},
          {"sample",
           {{"random",
             {{"rmin", f.rmin},
              {"rmax", f.rmax},
              {"lx", lx},
              {"ly", ly},
              {"porosity", r.porosity},
              {"periodic_x", false},
              {"periodic_y", true},
              {"bond_tolerance_rmin", f.bond_tolerance_rmin},
              {"fit", "adjust_ly"},
              {"seed", in.target.verification.first_seed}}}}},
          {"material", material},
          {"initial", {{"displacement", json::array({{{"pulse", {{"component", "y"}, {"amplitude", 1e-3 * L}, {"wavelength", L}}}}})}}},
          {"boundary", {{"fixed_edges", json::array({"right"})}}},
          {"time", {{"duration", duration}, {"safety", 0.8}}},
          {"wave", {{"pairs", 4}, {"seed", 1}}},
          {"outputs", {{"energy_every", 10}}}};
}

}  // namespace ddem
