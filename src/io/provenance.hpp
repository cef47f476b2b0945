#pragma once
// Provenance carried by every output (project standard): git revision, inputs, date, machine.
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace ddem {

/// {"ddem_version", "git_revision", "date_utc", "host", "cpu", "cores", "command",
///  "inputs": {...}}
nlohmann::json provenance(const std::string& command, const nlohmann::json& inputs);

/// {"path": path as given, "bytes": size, "sha256": digest of the contents} of an input file, so
/// a result names exactly the data it came from (`sha256sum FILE` checks it): of `bytes`, the
/// contents ddem read and parsed from `path` (the readers' fingerprint arguments, e.g.
/// io/json_file.hpp's read_json_file), so that the record and what was used are one read.
nlohmann::json fingerprint_of(const std::string& path, std::string_view bytes);

/// fingerprint_of the file at `path` as it is now: for a file read by a streaming reader (a
/// LAMMPS dump) or only checked (a scene against an export's record).
nlohmann::json file_fingerprint(const std::string& path);

/// The paths of a list of fingerprints, in order.
std::vector<std::string> fingerprint_paths(const nlohmann::json& prints);

}  // namespace ddem
