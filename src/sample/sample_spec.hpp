#pragma once
// What sample to build, as a typed value: the one description that scenes, studies and
// calibration share, and the one function that builds it (make_sample).
//
//   file    a sample already read from a file (io/ reads it: only io/ knows JSON); carried here
//           by value with its source and SHA-256, so the spec stays a self-contained value;
//   hex     the hexagonal lattice (hex_lattice.hpp);
//   random  the random dense packing (random_packing.hpp), e.g. periodic_cell() below;
// then optionally tiled [nx, ny] along periodic axes (tiling.hpp).
//
// canonical() writes every field that changes the built sample, numbers in shortest round-trip
// form, in a fixed order: equal canonical texts <=> bit-identical samples (for a file, equal
// digests). Study points use it in their stable keys.
#include <cstdint>
#include <memory>
#include <string>
#include <variant>

#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"
#include "sample/sample.hpp"

namespace ddem {

/// A sample that was read from a file.
struct GivenSample {
  std::shared_ptr<const Sample> sample;
  std::string source;  ///< where it came from (path as given), for messages and provenance
  std::string sha256;  ///< of the file's bytes: the sample's identity in canonical()
};

struct SampleSpec {
  std::variant<GivenSample, HexLatticeParams, RandomPackingParams> source;
  int tile_x = 1, tile_y = 1;  ///< copies along x and y (>= 1; > 1 only on a periodic axis)
};

/// Builds the sample. Throws InputError whose problems sit at the part of the spec they concern
/// ("hex/nx", "random/rmin", "tile/0"), so a reader places them under the spec's JSON pointer
/// (InputError::within) and names its file.
/// progress: the random packing's (make_random_packing).
Sample make_sample(const SampleSpec& spec, const ProgressLine& progress = {});

/// The canonical text of the spec (see the header).
std::string canonical(const SampleSpec& spec);

/// Parameters of a square cell periodic in x and y holding exactly n discs with radii uniform in
/// [rmin, rmax] at the exact nominal porosity (fit = scale_radii: the side comes from the
/// expected disc area, then the radii are scaled by well under 1 % to make the porosity exact).
/// The tables' cell (design.md §6: periodic, the generator's family).
RandomPackingParams periodic_cell(double rmin, double rmax, double porosity, std::size_t n,
                                  std::uint64_t seed, double bond_tolerance_rmin = 0.05);

/// Mean disc diameter of radii uniform in [rmin, rmax]: rmin + rmax.
inline double mean_diameter(double rmin, double rmax) { return rmin + rmax; }

}  // namespace ddem
