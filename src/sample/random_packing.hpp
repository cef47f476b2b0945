#pragma once
// Random dense polydisperse packing of bonded discs (the seed paper's kind of sample).
//
// Algorithm (deterministic, thread safe, no global state):
//  1. Radii r_k = rmin + (rmax - rmin) u_k with u_k = (g() >> 11) 2^-53 in [0, 1) from a
//     std::mt19937_64 seeded with `seed` (our own mapping: std::uniform_real_distribution's
//     output is implementation defined, this one is the same on every platform).
//  2. Count N: n_particles if > 0; otherwise the N whose cumulative disc area sum_{k<N} pi r_k^2
//     is closest to (1 - porosity) lx ly (draws continue in sequence).
//  3. Exact nominal porosity, sum(pi r^2) / (Lx Ly) = 1 - porosity to round-off (~1e-16), by
//     `fit`: adjust_ly (default; the seed's choice: Ly = sum(pi r^2) / ((1 - porosity) lx)),
//     adjust_lx, or scale_radii (r *= sqrt((1 - porosity) lx ly / sum(pi r^2)); radii may then
//     leave [rmin, rmax] by that factor). With n_particles > 0 the adjusted length's nominal value
//     is not used (may be 0).
//  4. Initial centres uniform in the box (walled axes: in [lo + r, hi - r]), 2 draws per disc
//     after the radii; spatially sorted (see 6).
//  5. FIRE 2.0 (Guenole et al. 2020, semi-implicit Euler, unit masses) minimises the harmonic
//     overlap energy U = sum (k/2) delta^2 over disc-disc overlaps (nearest periodic image) and,
//     on walled axes, disc-wall overlaps delta = r - (distance of the centre to the wall). Pairs
//     come from a Verlet list (closer than r_i + r_j + skin, skin = rmin), rebuilt on the cell
//     grid when a disc has moved more than half the skin. Converged when the largest force on a
//     disc, relative to k rmin, drops below fire_tolerance (default 1e-9: equilibrium positions
//     to ~1e-9 rmin), or U = 0 (a loose packing with no overlap left). Non-convergence within
//     max_iterations is not an error (the sample is stress free either way, bonds store r0):
//     the report and `origin` say so.
//  6. Periodic coordinates wrapped into [lo, hi); walled ones are then inside [lo, hi] (checked:
//     NumericalError otherwise). Particles are renumbered for memory locality: bands of width
//     about 2 rmax across the longer box side, bands in order along it, alternate bands
//     traversed in opposite directions (snake order), so bonded discs are at most a few bands
//     (~ 2 (L_short / r) particles) apart in index.
//  7. make_bonds(gap tolerance = bond_tolerance_rmin rmin, default 0.05 rmin): overlaps of a few % of r
//     are expected at the seed's solid fraction (0.8987, denser than random jamming, ~0.84)
//     and are stored in r0, so the sample is stress free. fixed is left empty (the experiment
//     picks its edges, see edges.hpp).
//
// Reachable porosity, measured (radii U[1.003e-4, 1.449e-4] m, default 0.05 rmin bond gap,
// fully periodic cells of 5000 discs, 3 seeds each; Z spread between seeds <= 0.04 up to
// n = 0.18, <= 0.16 above; "<2" and "0" count discs with fewer than 2 / no bonds per 5000):
//     n      Z     <2    0   mean h0/r  max h0/r   regime
//   0.01   5.46     0    0    0.119     0.41      jammed, heavily overlapped
//   0.03   5.38     0    0    0.103     0.37
//   0.05   5.29     0    0    0.088     0.32
//   0.07   5.18   0.3  0.3    0.072     0.28
//   0.09   5.05     0    0    0.055     0.22
//   0.1013 4.98   0.3    0    0.046     0.19      the seed's (strip of 682: Z 4.90-4.96)
//   0.12   4.83   4.7    0    0.031     0.13
//   0.14   4.63   4.0  1.3    0.015     0.08
//   0.16   4.35    21    3    0.0002    0.002     random jamming: FIRE is slowest (~7e4 its)
//   0.18   4.06    49    9    0         0         loose: the relaxation stops once no overlap
//   0.20   3.80   121   26    0         0           is left, so Z counts near-contacts within
//   0.22   3.56   222   51    0         0           the bond gap and depends on it
//   0.24   3.27   412  112    0         0
//   0.26   3.06   567  173    0         0
//   0.28   2.84   775  253    0         0         Z < 3: the network is not rigid
//   0.30   2.64  1005  347    0         0
// So dense elastic samples are reachable for n in about [0.01, 0.16] (overlaps grow to tens
// of % of r at the low end: n >= 0.05 keeps the largest below a third of a radius); loose
// ones down to Z ~ 3 at n ~ 0.26, with a growing share of rattlers.
//
// Cost (Release, one core): 682 discs ~0.03 s (~2500 FIRE iterations); 5000 discs ~0.3-0.5 s;
// 5e4 discs 12-20 s (10-17k iterations: the count grows with N). For 10^6 discs tile a
// 5000-disc periodic cell (tiling.hpp): ~0.7 s in all.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "core/progress_line.hpp"
#include "sample/sample.hpp"

namespace ddem {

/// How the exact nominal porosity is reached (step 3 above).
enum class PorosityFit { adjust_ly, adjust_lx, scale_radii };

/// "adjust_ly", "adjust_lx", "scale_radii": the one PorosityFit <-> name table.
std::string_view porosity_fit_name(PorosityFit f);
std::optional<PorosityFit> parse_porosity_fit(std::string_view name);
std::array<std::string_view, 3> porosity_fit_names();

struct RandomPackingParams {
  double rmin = 0, rmax = 0;  ///< radius range (m), 0 < rmin <= rmax
  double lx = 0, ly = 0;      ///< nominal box (m), origin at (0, 0); see `fit`
  double porosity = 0;        ///< nominal porosity 1 - sum(pi r^2) / (Lx Ly), in (0, 1)
  bool periodic_x = false, periodic_y = true;
  std::uint64_t seed = 1;
  std::size_t n_particles = 0;  ///< 0: from the nominal box (step 2); else exactly this many
  PorosityFit fit = PorosityFit::adjust_ly;
  double bond_tolerance_rmin = 0.05;     ///< bonding gap / rmin, >= 0 (0: touching or overlapping only)
  /// The bonding gap (m) of step 7.
  double bond_gap() const { return bond_tolerance_rmin * rmin; }
  double fire_tolerance = 1e-9;          ///< max |F_i| / (k rmin) at convergence, > 0
  std::size_t max_iterations = 1000000;  ///< FIRE iteration cap
};

/// What the generator did (the sample's own statistics come from compute_stats).
struct RandomPackingReport {
  std::size_t iterations = 0;  ///< FIRE iterations run
  std::size_t rebuilds = 0;    ///< Verlet list builds
  double residual = 0;         ///< final max |F_i| / (k rmin)
  bool converged = false;
  double overlap_energy = 0;  ///< final U / (k rmin^2)
};

/// Builds the packing (see the algorithm above). Same params => bit-identical sample.
/// Throws InputError (one line per problem) for invalid parameters, including a final periodic
/// length not exceeding 2 (2 rmax + max(bond gap, Verlet skin)) or a walled length <= 2 rmax.
/// progress: one line as the relaxation starts, then one every kProgressIterations FIRE
/// iterations (its force residual against fire_tolerance): 1e5 discs take ~60 s.
Sample make_random_packing(const RandomPackingParams& p, RandomPackingReport* report = nullptr,
                           const ProgressLine& progress = {});
constexpr std::size_t kProgressIterations = 2000;

}  // namespace ddem
