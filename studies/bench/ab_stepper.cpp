// A/B of the explicit stepper: another revision's solve/stepper.cpp (compiled into namespace
// ddem::ab_base by studies/bench/ab-stepper.sh) against this tree's, in one process.
//
// On a shared machine, runs one after the other varied by +-50 % (a neighbour's load drifts
// over seconds), so a 5 % change could not be told from noise. Here both steppers step copies
// of one system in alternating rounds of `slice` seconds (the order swapped every round), each
// round the same number of steps for both: their rates in one round see the same load, and the
// states after the last round must be bit-identical (printed: same-bits or DIFFERENT). The
// figure is the quartiles of the per-round ratio this / base (its spread: +-4 % on a loaded
// 2-core VM). Cases: DEM and DDEM (block_jacobi, kn/Ep 1, nu_p 0.3), finite and small strain,
// kt/kn 0 and 0.5, on `ddem bench`'s 5e4-disc case (its 2500-disc periodic cell tiled 20 x 1).
// Usage: ab_stepper [slice_s=0.05] [rounds=60] [case=-1: all; 0-7] [tiles_x=20] [threads=1]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "experiment/initial_fields.hpp"
#include "sample/sample_spec.hpp"
#include "sample/random_packing.hpp"
#include "sample/tiling.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

namespace ddem::ab_base {
std::unique_ptr<Stepper> base_make_stepper(System& system, const StepperOptions& options);
}

namespace {

using namespace ddem;

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  const double slice = argc > 1 ? std::atof(argv[1]) : 0.05;
  const int rounds = argc > 2 ? std::max(2, std::atoi(argv[2])) : 60;
  const int only = argc > 3 ? std::atoi(argv[3]) : -1;
  const int tiles = argc > 4 ? std::max(1, std::atoi(argv[4])) : 20;
  const int threads = argc > 5 ? std::max(1, std::atoi(argv[5])) : 1;
  const Sample sample = tile(make_random_packing(periodic_cell(1.003e-4, 1.449e-4, 0.1013, 2500, 2026)), tiles, 1);
  const auto n = static_cast<double>(sample.size());
  std::printf("%zu discs, %d thread(s), %d rounds of %g s; ratio = this tree / base per round\n",
              sample.size(), threads, rounds, slice);
  for (int c = 0; c < 8; ++c) {
    if (only >= 0 && c != only) continue;
    const bool ddem = c >= 4, small = (c / 2) % 2 == 1;
    const double kt_over_kn = c % 2 ? 0.5 : 0.0;
    Material m;
    m.kn = 1e10;
    m.kt = kt_over_kn * m.kn;
    m.rho_p = 2000;
    m.kinematics = small ? Kinematics::small_strain : Kinematics::finite;
    if (ddem) {
      m.model = Model::ddem;
      m.ep = m.kn;
      m.nu_p = 0.3;
      m.strain_scheme = StrainScheme::block_jacobi;
    }
    std::unique_ptr<System> system[2];
    std::unique_ptr<Stepper> stepper[2];
    for (int v = 0; v < 2; ++v) {  // 0: base, 1: this tree
      system[v] = std::make_unique<System>(sample, m);
      System& s = *system[v];
      apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.6 * s.box.lx(), s.box.xlo}}, {});
      StepperOptions o{0.8 * 2 / std::sqrt(omega_max_squared_bound(s)), 0, {}};
      o.threads = threads;
      stepper[v] = v ? make_stepper(s, o) : ab_base::base_make_stepper(s, o);
    }
    using Clock = std::chrono::steady_clock;
    const auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
    // Steps per round: as many as the base takes in one slice.
    std::int64_t steps = 0;
    const auto start = Clock::now();
    while (since(start) < slice) {
      stepper[0]->advance(1);
      ++steps;
    }
    stepper[1]->advance(steps);
    std::vector<double> rate[2], ratio;
    for (int r = 0; r < rounds; ++r) {
      for (int k = 0; k < 2; ++k) {
        const int v = r % 2 ? 1 - k : k;
        const auto t = Clock::now();
        stepper[v]->advance(steps);
        rate[v].push_back(n * static_cast<double>(steps) / since(t));
      }
      ratio.push_back(rate[1].back() / rate[0].back());
    }
    const System &a = *system[0], &b = *system[1];
    const bool same = a.x == b.x && a.y == b.y && a.vx == b.vx && a.vy == b.vy && a.theta == b.theta &&
                      a.omega == b.omega && a.strain == b.strain;
    std::printf("%-4s %-12s kt/kn %.1f: base %.3e, this %.3e particle-steps/s (medians); ratio q25 %.3f "
                "median %.3f q75 %.3f; %s\n",
                ddem ? "ddem" : "dem", small ? "small_strain" : "finite", kt_over_kn, quantile(rate[0], 0.5),
                quantile(rate[1], 0.5), quantile(ratio, 0.25), quantile(ratio, 0.5), quantile(ratio, 0.75),
                same ? "same-bits" : "DIFFERENT");
  }
}
