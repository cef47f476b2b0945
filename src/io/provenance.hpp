#pragma once
// Provenance carried by every output (project standard): git revision, inputs, date, machine.
#include <string>

#include <nlohmann/json.hpp>

namespace ddem {

/// {"ddem_version", "git_revision", "date_utc", "host", "cpu", "command", "inputs": {...}}
nlohmann::json provenance(const std::string& command, const nlohmann::json& inputs);

}  // namespace ddem
