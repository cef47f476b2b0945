#pragma once
// The suite's one tolerance helper (conventions.md: "Tests that prove physics").
// close(a, b, rel) is |a - b| <= rel * max(|a|, |b|, floor). Every call states why its `rel` holds.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace ddem::test {

/// Round-off level for quantities computed in O(10^3) double operations.
constexpr double kRoundOff = 1e-12;

inline bool close(double a, double b, double rel, double floor = 0.0) {
  const double scale = std::max({std::abs(a), std::abs(b), floor});
  return std::abs(a - b) <= rel * scale;
}

inline double rel_diff(double a, double b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale == 0 ? 0 : std::abs(a - b) / scale;
}

}  // namespace ddem::test

// REQUIRE_CLOSE(a, b, rel): fails with both values and their relative difference.
#define REQUIRE_CLOSE(a, b, rel)                                                     \
  do {                                                                               \
    const double ddem_a_ = (a), ddem_b_ = (b);                                       \
    INFO(#a " = " << ddem_a_ << ", " #b " = " << ddem_b_                             \
                  << ", rel diff = " << ::ddem::test::rel_diff(ddem_a_, ddem_b_)     \
                  << " (tolerance " << (rel) << ")");                                \
    REQUIRE(::ddem::test::close(ddem_a_, ddem_b_, (rel)));                           \
  } while (0)
