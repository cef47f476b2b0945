#pragma once
// The in-plane stress of a 2D sample, shared by the static solver (solve/static_solver.hpp) and
// the dynamic measurement (measure/stress.hpp). It lives in solve/ because the static solver
// reports stresses and solve/ must not depend on measure/ (design.md §7: data flows one way).
namespace ddem {

/// Symmetric in-plane Cauchy stress (Pa = N/m^2 of the plane, per unit thickness).
/// Continuum sign convention: tension positive.
struct Stress2 {
  double xx = 0, yy = 0, xy = 0;
};

}  // namespace ddem
