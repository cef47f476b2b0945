#pragma once
// Provenance carried by every output (project standard): git revision, inputs, date, machine.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ddem {

/// {"ddem_version", "git_revision", "date_utc", "host", "cpu", "cores", "command",
///  "inputs": {...}}
nlohmann::json provenance(const std::string& command, const nlohmann::json& inputs);

/// {"path": path as given, "bytes": size, "sha256": digest of the contents} of an input file, so
/// a result names exactly the data it came from (`sha256sum FILE` checks it).
nlohmann::json file_fingerprint(const std::string& path);

/// file_fingerprint of each path, in order.
nlohmann::json file_fingerprints(const std::vector<std::string>& paths);

}  // namespace ddem
