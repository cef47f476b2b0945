#pragma once
// Sample edges: which discs touch a side of the box (boundary conditions, probes).
// The one place that maps Edge to and from its JSON/CLI name.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "sample/sample.hpp"

namespace ddem {

enum class Edge { left, right, bottom, top };

/// "left", "right", "bottom", "top".
std::string_view edge_name(Edge e);
/// The Edge called `name` (exact, lower case), or nullopt.
std::optional<Edge> parse_edge(std::string_view name);
/// Every valid name, in enum order (for "expected one of: ..." messages).
std::array<std::string_view, 4> edge_names();

/// Particles reaching within `tolerance` (m) of an edge of s.box, ascending:
///   left: x_i - r_i < xlo + tol,   right: x_i + r_i > xhi - tol,
///   bottom: y_i - r_i < ylo + tol, top: y_i + r_i > yhi - tol.
/// (The seed's fixed_rule is `right` with tol = bond_tolerance_gap_m.) On a periodic axis this
/// is simply the discs crossing that side of the wrapped box.
std::vector<std::int32_t> particles_at_edge(const Sample& s, Edge edge, double tolerance);

}  // namespace ddem
