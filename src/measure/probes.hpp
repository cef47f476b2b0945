#pragma once
// Receiver histories: displacement and full-step velocity of chosen particles over time.
// Only the requested particles are read, and only at the requested steps.
#include <cstdint>
#include <string>
#include <vector>

#include "solve/system.hpp"

namespace ddem {

struct ProbeHistory {
  std::vector<std::int32_t> particles;  ///< particle index of each probe
  std::vector<double> time;             ///< sample times (s)
  /// Quantities per probe and time: ux, uy, vx, vy (m, m/s), and theta (rad) with rotations.
  std::vector<std::string> quantities;
  std::vector<double> values;  ///< [time][probe][quantity], row-major

  double at(std::size_t t, std::size_t probe, std::size_t q) const {
    return values[(t * particles.size() + probe) * quantities.size() + q];
  }
};

/// An empty history for `particles` of `system` (names the quantities).
ProbeHistory make_probe_history(const System& system, std::vector<std::int32_t> particles);

/// Appends the current step of `system` to `history`.
void record(const System& system, ProbeHistory& history);

}  // namespace ddem
