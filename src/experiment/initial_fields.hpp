#pragma once
// Prescribed initial displacement and velocity fields (design.md §5). Fields are functions of the
// reference position; several fields add up. Fixed particles receive none.
//
// The bonds' rest state is the undisplaced sample: a displacement field is applied after bonding,
// so a pulse starts stressed (the total tangential law of physics/bond_law.hpp carries it).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "solve/system.hpp"

namespace ddem {

enum class Axis { x, y };
std::string_view to_string(Axis a);
std::optional<Axis> parse_axis(std::string_view s);

/// The seed's pulse (Eq. 6): f(x) = A (cos(2 pi (x - x_start) / L) + 1) for
/// 0 <= x - x_start <= L/2, zero elsewhere, along `component` (y: shear, x: longitudinal).
struct CosinePulse {
  Axis component = Axis::y;
  double amplitude = 0;   ///< A (m, or m/s for a velocity field)
  double wavelength = 0;  ///< L (m)
  double x_start = 0;     ///< left end of the pulse (m); the sample's left edge by default
};

/// f(X) = G (X - origin): a uniform strain (or velocity gradient, e.g. a rigid rotation).
struct AffineField {
  CellGradient gradient;
  double origin_x = 0, origin_y = 0;
};

struct UniformField {
  double x = 0, y = 0;
};

/// Independent uniform values in [-amplitude, amplitude] per particle and component, seeded.
struct RandomField {
  double amplitude = 0;
  std::uint64_t seed = 1;
};

using Field = std::variant<CosinePulse, AffineField, UniformField, RandomField>;

/// Value of a field at particle i (index for the random field).
void field_value(const Field& f, std::size_t i, double x, double y, double& fx, double& fy);

/// Adds the displacement fields to positions and the velocity fields to velocities.
void apply_initial_fields(System& s, const std::vector<Field>& displacement,
                          const std::vector<Field>& velocity);

}  // namespace ddem
