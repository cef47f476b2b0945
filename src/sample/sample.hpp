#pragma once
// A bonded-disc sample: the geometry every later stage starts from.
//
// Units SI. Discs are cylinders of the scene's thickness; the sample itself is purely geometric
// (no material): masses and stiffnesses come from physics/material.hpp.
//
// Periodicity: a periodic axis of length L identifies x and x + L. A bond joins particle i to the
// periodic image of j shifted by (img_x * Lx, img_y * Ly): branch vector
//   d = (x_j + img_x Lx, y_j + img_y Ly) - (x_i, y_i),
// with img in {-1, 0, 1}. Its stress-free centre distance is r0 (so h0 = r_i + r_j - r0 is the
// overlap stored at bonding and the built sample is stress free).
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace ddem {

/// Axis-aligned rectangular box of the reference (undeformed) sample.
struct Box {
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  bool periodic_x = false, periodic_y = false;
  double lx() const { return xhi - xlo; }
  double ly() const { return yhi - ylo; }
  double area() const { return lx() * ly(); }
};

struct Bond {
  std::int32_t i = 0, j = 0;        ///< particle indices, i != j
  std::int8_t img_x = 0, img_y = 0; ///< periodic image of j seen from i
  double r0 = 0;                    ///< stress-free centre distance (m)
};

/// Most particles a sample may have (generated, read or tiled): about 10 GB of solver state at
/// ~200 bytes per particle, the memory of a large workstation; beyond it, use an MPI code (the
/// LAMMPS export). Checked before anything that large is allocated.
inline constexpr std::size_t kMaxParticles = 50'000'000;

struct Sample {
  Box box;
  std::vector<double> x, y, r;      ///< centres and radii (m), structure of arrays
  std::vector<Bond> bonds;          ///< sorted by (i, j), i < j: each pair once
  std::vector<std::int32_t> fixed;  ///< particles held at their reference position, sorted
  std::string origin;               ///< how it was made (file, generator settings), for provenance

  std::size_t size() const { return r.size(); }
};

/// Branch vector of bond b in the reference configuration (from i to the image of j).
inline void reference_branch(const Sample& s, const Bond& b, double& dx, double& dy) {
  dx = s.x[b.j] + b.img_x * s.box.lx() - s.x[b.i];
  dy = s.y[b.j] + b.img_y * s.box.ly() - s.y[b.i];
}

/// What a generator reports and every result records (design.md §1).
struct SampleStats {
  std::size_t n_particles = 0, n_bonds = 0;
  double solid_fraction = 0;  ///< sum of disc areas / box area (overlaps not subtracted)
  double porosity = 0;        ///< 1 - solid_fraction
  double mean_coordination = 0;                ///< Z = 2 n_bonds / n_particles
  std::vector<std::int32_t> under_two_bonds;   ///< particles with 0 or 1 bond
  double mean_overlap_rel = 0;  ///< mean of h0 / min(r_i, r_j) over overlapping bonds
  double max_overlap_rel = 0;
  /// bulk density rho_p (1 - n) of the sample for a particle density rho_p.
  double bulk_density(double rho_p) const { return rho_p * solid_fraction; }
};

SampleStats compute_stats(const Sample& s);

/// Sum of pi r^2 over `r` (m^2 per unit thickness), compensated (Neumaier) so the result is within
/// about one ulp of the exact sum of the rounded terms whatever the order of r: a renumbering
/// never changes a sample's porosity beyond round-off.
double total_disc_area(const std::vector<double>& r);

/// Relative tolerance of the stress-free invariant |r0 - |d|| <= kStressFreeRel * r0 (d from
/// reference_branch). Far above the round-off of one branch vector (~1e-16 L / r0 even for
/// 10^6-disc boxes), far below any real mistake (a wrong image or index changes |d| by O(r));
/// a sample file therefore needs at least ~10 significant digits.
constexpr double kStressFreeRel = 1e-9;

/// Checks the invariants above; returns one problem per violation (empty when valid), at
/// "box", "particles/I", "bonds/K" or "fixed/K" (the sample file's pointers, without the "/"):
/// box finite with hi > lo; x, y, r of equal length; radii > 0; centres in [lo, hi) on a periodic
/// axis and in [lo, hi] on a walled one; bonds with indices in range, i < j, sorted by (i, j),
/// each pair once, images in {-1, 0, 1} and 0 on walled axes, r0 > 0 and stress free
/// (kStressFreeRel); fixed in range, sorted, unique.
std::vector<Problem> check_sample(const Sample& s);

/// Sorts bonds by (i, j) with i < j, flipping the image sign where a bond is reversed.
void normalise_bonds(Sample& s);

/// An order of the particles for locality: bands `band` wide across the box's longer side, in
/// sequence, each walked in snake order (ties by index). Particles bonded across a band are
/// then at most about two bands' populations apart in the order. Returns order[k] = the
/// particle to number k.
std::vector<std::size_t> band_order(const Box& box, double band, const std::vector<double>& x,
                                    const std::vector<double>& y);

/// Renumbers the particles of `s` so that new particle k is old particle order[k] (a
/// permutation): centres, radii, bonds (normalised) and fixed particles follow.
void renumber(Sample& s, const std::vector<std::size_t>& order);
/// v[k] <- v[order[k]]: one per-particle array renumbered as renumber() does.
void permute(std::vector<double>& v, const std::vector<std::size_t>& order);

}  // namespace ddem
