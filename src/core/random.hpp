#pragma once
// Portable, seeded random numbers: the same values on every platform and standard library
// (std::uniform_*_distribution's output is implementation defined, so it is never used).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>

namespace ddem {

/// Uniform double in [0, 1) from the top 53 bits of a 64-bit word.
inline double unit_interval(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// Uniform double in [0, 1) from a std::mt19937_64.
inline double uniform01(std::mt19937_64& g) { return unit_interval(g()); }

/// Uniform index in [0, n), n >= 1.
inline std::size_t uniform_index(std::mt19937_64& g, std::size_t n) {
  return std::min(static_cast<std::size_t>(uniform01(g) * static_cast<double>(n)), n - 1);
}

/// splitmix64's output function: a well-mixed 64-bit hash of z.
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// splitmix64 generator step: advances `state` and returns the next word.
inline std::uint64_t splitmix64(std::uint64_t& state) { return mix64(state += 0x9E3779B97F4A7C15ull); }

}  // namespace ddem
