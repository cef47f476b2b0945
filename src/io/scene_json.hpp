#pragma once
// Scene files (schemas/scene.schema.json) -> typed Scene (experiment/scene.hpp), and the
// outputs of a run. Only io/ and cli/ know JSON.
//
// Reading: syntax -> schema (the embedded schema file: structure, types, limits, unknown keys)
// -> defaults filled in from the schema -> semantic checks the schema cannot state -> sample
// built (file read, or generated). Every problem is one line "FILE: /json/pointer = value: rule";
// all problems of a stage are collected before InputError is thrown.
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/scene.hpp"
#include "io/json_schema.hpp"
#include "experiment/wave.hpp"
#include "sample/sample_spec.hpp"

namespace ddem {

struct SceneInput {
  Scene scene;
  std::optional<WaveReceivers> wave;  ///< present: the scene is a wave test
  nlohmann::json resolved;  ///< the scene with every default filled in
  std::string path;
  SampleSpec sample_spec;  ///< what scene.sample was built from
  /// The files read, the scene then its sample file if any, as fingerprints (io/provenance.hpp)
  /// of the bytes parsed, before the sample is built or anything computed: a file edited or
  /// removed during a long run changes neither the provenance of its outputs nor the outcome.
  /// Their paths: fingerprint_paths(files).
  nlohmann::json files = nlohmann::json::array();
};

/// progress: the sample's build (make_sample), the one long part of reading a scene.
SceneInput read_scene(const std::string& path, const ProgressLine& progress = {});

/// Summary of a run (steps, dt, dt_cr, energies, wall time, particle-steps per second, ...).
nlohmann::json summary_json(const SceneResult& result);

/// The wave test's measurements and prediction.
nlohmann::json wave_json(const WaveResult& result);

/// CSV texts: "t,<probe>_ux,..." and "t,kinetic,rotational,normal,tangential,particle,total,
/// leapfrog_invariant" (total: full-step energy; leapfrog_invariant: the conserved one).
std::string probes_csv(const ProbeHistory& history);
std::string energy_csv(const std::vector<EnergySample>& energy);

}  // namespace ddem
