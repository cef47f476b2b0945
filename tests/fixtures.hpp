#pragma once
// Shared test fixtures: the samples and materials most tests start from.
#include <string>

#include "io/sample_json.hpp"
#include "physics/ddem.hpp"
#include "physics/material.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"
#include "solve/system.hpp"

namespace ddem::test {

/// Hexagonal lattice of n x n discs of radius 1e-4 m.
inline Sample hex_cell(int n, HexPeriodicity periodicity = HexPeriodicity::xy) {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = n;
  p.ny = n;
  p.periodicity = periodicity;
  return make_hex_lattice(p);
}

/// A strip of nx x ny discs (radius 1e-4 m), periodic in y only: the wave and strip tests'.
inline Sample hex_strip(int nx, int ny) {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = nx;
  p.ny = ny;
  p.periodicity = HexPeriodicity::y_only;
  return make_hex_lattice(p);
}

/// The seed paper's material: kn = 10 GPa, rho_p = 2000 kg/m^3, with kt = a kn.
inline Material dem_material(double a, Kinematics k = Kinematics::finite) {
  Material m;
  m.kn = 1e10;
  m.kt = a * m.kn;
  m.rho_p = 2000;
  m.kinematics = k;
  return m;
}

/// The same with deformable particles.
inline Material ddem_material(double a, double kn_over_ep, double nu_p, Plane plane,
                              StrainScheme scheme) {
  Material m = dem_material(a);
  m.model = Model::ddem;
  m.ep = m.kn / kn_over_ep;
  m.nu_p = nu_p;
  m.plane = plane;
  m.strain_scheme = scheme;
  return m;
}

/// The sample cut free: bonds across periodic boundaries removed, no fixed particles, no
/// periodic axis.
inline Sample cut_free(Sample s) {
  std::vector<Bond> inner;
  for (const Bond& b : s.bonds)
    if (b.img_x == 0 && b.img_y == 0) inner.push_back(b);
  s.bonds = inner;
  s.fixed.clear();
  s.box.periodic_x = s.box.periodic_y = false;
  return s;
}

/// Macroscopic displacement gradient of Voigt strain k (0: xx, 1: yy, 2: engineering shear) of
/// size e.
inline CellGradient strain(int k, double e = 1) {
  CellGradient g;
  if (k == 0) g.xx = e;
  if (k == 1) g.yy = e;
  if (k == 2) g.xy = g.yx = e / 2;
  return g;
}

/// Random packing parameters at the seed's radii and porosity (0.1013), box lx x ly, periodic in
/// y and (periodic_x) in x.
inline RandomPackingParams seed_packing(double lx, double ly, bool periodic_x) {
  RandomPackingParams p;
  p.rmin = 1.003e-4;
  p.rmax = 1.449e-4;
  p.lx = lx;
  p.ly = ly;
  p.porosity = 0.1013;
  p.periodic_x = periodic_x;
  p.periodic_y = true;
  return p;
}

/// A small doubly periodic random packing (seed radii, porosity 0.1013, radii scaled to fit).
inline Sample small_random(std::uint64_t seed, std::size_t n = 300) {
  RandomPackingParams p = seed_packing(4e-3, 4e-3, true);
  p.n_particles = n;
  p.seed = seed;
  p.fit = PorosityFit::scale_radii;
  return make_random_packing(p);
}

/// Inverse of a 3x3 Voigt matrix (stiffness <-> compliance), by cofactors.
inline Mat3 inverse(const Mat3& a) {
  const double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                     a[2] * (a[3] * a[7] - a[4] * a[6]);
  return {(a[4] * a[8] - a[5] * a[7]) / det, (a[2] * a[7] - a[1] * a[8]) / det,
          (a[1] * a[5] - a[2] * a[4]) / det, (a[5] * a[6] - a[3] * a[8]) / det,
          (a[0] * a[8] - a[2] * a[6]) / det, (a[2] * a[3] - a[0] * a[5]) / det,
          (a[3] * a[7] - a[4] * a[6]) / det, (a[1] * a[6] - a[0] * a[7]) / det,
          (a[0] * a[4] - a[1] * a[3]) / det};
}

/// data/seed682.json, the reference sample
inline Sample seed_sample() {
  return read_sample_json(std::string(DDEM_DATA_DIR) + "/seed682.json");
}

}  // namespace ddem::test
