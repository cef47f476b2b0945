#pragma once
// What one study point measures: the columns of each experiment kind (declared once, here) and
// the call that runs a point on its built sample.
//
// Every value is dimensionless (design.md §6): moduli over kn, wave speeds over sqrt(kn / rho)
// with rho the sample's bulk density rho_p (1 - n). E and nu appear in both plane readings
// (phi_E_plane_strain = E / kn read in plane strain, ...). c_l is sqrt(C11 / rho) of the
// isotropic projection, which is the seed's Eq. (1) in the plane-strain reading (design.md §1).
#include <string>
#include <vector>

#include "sample/sample.hpp"
#include "study/study.hpp"

namespace ddem {

/// What a column measures, which decides how it is interpolated between table nodes
/// (study/interpolate.hpp: line_scale): a modulus (a stiffness over kn), a wave speed, or
/// anything else.
enum class Quantity { other, modulus, speed };

/// A column that is a function of two others of its experiment, node by node (E, nu and the
/// continuum speeds of the isotropic stiffness (K, mu)). It is interpolated as that function of
/// their interpolated values (study/interpolate.hpp), so that the E, nu and speeds a query gets
/// are those of one interpolated stiffness.
struct Derivation {
  std::string a, b;                          ///< the columns it is a function of
  double (*f)(double a, double b) = nullptr;  ///< nullptr: not derived
};

struct Column {
  Column(std::string name_, std::string description_, Quantity quantity_ = Quantity::other,
         Derivation derived_ = {})
      : name(std::move(name_)), description(std::move(description_)), quantity(quantity_),
        derived(std::move(derived_)) {}
  std::string name;
  std::string description;
  Quantity quantity;
  Derivation derived;
};

/// Column `name` as an experiment kind declares it, or nullptr.
const Column* declared_column(ExperimentKind kind, const std::string& name);

/// The value columns of an experiment kind, in order.
const std::vector<Column>& experiment_columns(ExperimentKind kind);

/// A point's result: ok with one value per column (NaN where a value does not apply), or a
/// failure with its reason (rejected input, numerical failure, singular network).
struct PointOutcome {
  bool ok = false;
  std::string reason;          ///< empty when ok
  std::vector<double> values;  ///< experiment_columns(kind).size() values when ok
  double seconds = 0;          ///< wall time of the point (not of its sample's generation)
  std::string revision;        ///< the build that computed it; empty: this one (git_revision())
};

/// Runs point `p` on `sample` (make_sample(p.sample)). Never throws for a failure of the
/// point itself (InputError, NumericalError become a failed outcome with the message); only
/// for a programming error.
PointOutcome run_point(const Point& p, const Sample& sample);

}  // namespace ddem
