#pragma once
// Calibration targets (schemas/target.schema.json) -> typed CalibrationTarget
// (calibrate/target.hpp); the calibration's outputs as JSON: calibrated.json and a scene file
// for `ddem run` with the calibrated material.
//
// Reading: syntax -> schema (structure, types, limits, defaults) -> check_target (the rules a
// schema cannot state). Every problem is one line "FILE: /json/pointer = value: rule"; all are
// collected before stopping (InputError).
#include <string>

#include <nlohmann/json.hpp>

#include "calibrate/calibrate.hpp"
#include "calibrate/verify.hpp"

namespace ddem {

struct TargetInput {
  CalibrationTarget target;
  nlohmann::json resolved;  ///< the target with every default filled in
  std::string path;
  nlohmann::json file;  ///< read_target: the fingerprint of the bytes parsed (io/provenance.hpp)
};

TargetInput read_target(const std::string& path);
/// The same from a parsed document; `file` names it in messages.
TargetInput target_from_json(const nlohmann::json& doc, const std::string& file);

/// calibrated.json: micro parameters with units, predictions in both readings, residuals,
/// uncertainty, NLopt stages, the family of an under-determined target, the verification (or
/// null), the resolved target and provenance.
nlohmann::json calibrated_json(const TargetInput& in, const CalibrationResult& r,
                               const Verification* v, const nlohmann::json& provenance);

/// The infeasible report (the same fields without an answer to use): best fit, reachable
/// ranges, suggestions.
nlohmann::json infeasible_json(const TargetInput& in, const CalibrationResult& r,
                               const nlohmann::json& provenance);

/// A scene (schemas/scene.schema.json) with the calibrated material: the seed's shear-pulse
/// test on a fresh random strip of the tables' family at the target's porosity.
nlohmann::json calibrated_scene_json(const TargetInput& in, const CalibrationResult& r,
                                     const PackingFamily& family);

}  // namespace ddem
