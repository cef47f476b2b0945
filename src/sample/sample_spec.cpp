#include "sample/sample_spec.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "sample/tiling.hpp"

namespace ddem {
namespace {

struct Canonical {
  std::ostringstream& o;
  void operator()(const GivenSample& g) const { o << "file;sha256=" << g.sha256; }
  void operator()(const HexLatticeParams& h) const {
    o << "hex;radius=" << format_number(h.radius) << ";nx=" << h.nx << ";ny=" << h.ny
      << ";periodic=" << hex_periodicity_name(h.periodicity);
  }
  void operator()(const RandomPackingParams& r) const {
    o << "random;rmin=" << format_number(r.rmin) << ";rmax=" << format_number(r.rmax) << ";lx=" << format_number(r.lx)
      << ";ly=" << format_number(r.ly) << ";porosity=" << format_number(r.porosity) << ";periodic_x=" << r.periodic_x
      << ";periodic_y=" << r.periodic_y << ";seed=" << r.seed << ";n=" << r.n_particles
      << ";fit=" << porosity_fit_name(r.fit) << ";bond_tolerance=" << format_number(r.bond_gap())
      << ";fire_tolerance=" << format_number(r.fire_tolerance) << ";max_iterations=" << r.max_iterations;
  }
};

}  // namespace

Sample make_sample(const SampleSpec& spec, const ProgressLine& progress) {
  Sample s;
  if (const auto* g = std::get_if<GivenSample>(&spec.source)) {
    if (!g->sample) throw std::logic_error("make_sample: a file spec without its sample");
    s = *g->sample;
  } else if (const auto* h = std::get_if<HexLatticeParams>(&spec.source)) {
    try {
      s = make_hex_lattice(*h);
    } catch (const InputError& e) {
      throw e.within("hex");
    }
  } else {
    try {
      s = make_random_packing(std::get<RandomPackingParams>(spec.source), nullptr, progress);
    } catch (const InputError& e) {
      throw e.within("random");
    }
  }
  if (spec.tile_x == 1 && spec.tile_y == 1) return s;
  return tile(s, spec.tile_x, spec.tile_y);
}

std::string canonical(const SampleSpec& spec) {
  std::ostringstream o;
  std::visit(Canonical{o}, spec.source);
  o << ";tile=" << spec.tile_x << "x" << spec.tile_y;
  return o.str();
}

RandomPackingParams periodic_cell(double rmin, double rmax, double porosity, std::size_t n,
                                  std::uint64_t seed, double bond_tolerance_rmin) {
  RandomPackingParams p;
  p.rmin = rmin;
  p.rmax = rmax;
  const double mean_r2 = (rmin * rmin + rmin * rmax + rmax * rmax) / 3;  // E[r^2], r ~ U[rmin, rmax]
  p.lx = p.ly = std::sqrt(static_cast<double>(n) * M_PI * mean_r2 / (1 - porosity));
  p.porosity = porosity;
  p.periodic_x = p.periodic_y = true;
  p.n_particles = n;
  p.seed = seed;
  p.fit = PorosityFit::scale_radii;
  p.bond_tolerance_rmin = bond_tolerance_rmin;
  return p;
}

}  // namespace ddem
