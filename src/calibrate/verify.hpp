#pragma once
// Verification of a calibration by direct simulation (design.md §6), with the calibrated
// parameters (kn, kt, Ep, nu_p, rho_p) on samples the tables never saw:
//  * static: periodic homogenisation of `realisations` fresh random periodic cells of
//    `n_particles` discs (seeds first_seed, first_seed + 1, ...; the tables use 1, 2, ...) of the
//    tables' family at the target porosity: E and nu (target's reading) with their scatter,
//    against the target;
//  * waves: the seed's shear and longitudinal wave tests (experiment/wave.hpp) on a fresh random
//    strip: the measured speed (peak-to-peak, band receivers) against the continuum prediction
//    of the calibrated E, nu and rho (design.md §1, Eq. 1), against the strip's own static
//    prediction, and against the target speed when one is given.
// Every part is a study point run by the study runner (study/runner.hpp) on `jobs` threads.
// Each with its error and wall time, and one verdict against the target tolerances (static:
// E within tol_E, nu within tol_nu; waves: within tol_c of a given speed, else within
// wave_tolerance of the calibrated continuum speed).
#include <string>
#include <vector>

#include "calibrate/calibrate.hpp"
#include "calibrate/target.hpp"
#include "study/study.hpp"

namespace ddem {

/// The packing family of the tables (radii, bond tolerance), read from a table's family.
struct PackingFamily {
  double rmin = 1.003e-4, rmax = 1.449e-4, bond_tolerance_rmin = 0.05;
  std::size_t n_particles = 0;  ///< of the table's cells
  std::size_t realisations = 0;
};
PackingFamily packing_family(const Table& table);

struct StaticCheck {
  std::size_t realisations = 0, failed = 0, n_particles = 0;
  double E = 0, E_sd = 0, nu = 0, nu_sd = 0;  ///< target's reading, mean and sd over realisations
  double E_error = 0;   ///< E / E_target - 1 (NaN without an E target)
  double nu_error = 0;  ///< nu - nu_target (NaN without a nu target)
  double c_l = 0, c_s = 0;  ///< continuum speeds of the fresh cells (m/s)
  bool pass = true;
  double seconds = 0;
  std::string failure;  ///< the reason of a failed realisation
};

struct WaveCheck {
  std::string kind;           ///< "shear", "longitudinal"
  bool ok = false;
  std::string failure;
  double measured = 0;        ///< m/s (peak-to-peak, band receivers)
  double strip_prediction = 0;  ///< m/s, from the strip's own static moduli
  double calibrated = 0;      ///< m/s, continuum speed of the calibrated E, nu, rho
  double target = 0;          ///< m/s, 0 when the target gives none
  double error_calibrated = 0, error_strip = 0, error_target = 0;  ///< measured / ref - 1
  double tolerance = 0;
  bool pass = true;
  std::size_t particles = 0;
  double wavelength_over_diameter = 0;
  double seconds = 0;
};

struct Verification {
  StaticCheck static_check;
  std::vector<WaveCheck> waves;
  bool pass = true;
  std::string verdict;  ///< one line
  double seconds = 0;
};

/// Runs the verification of `result` (feasible) for `target` with the tables' `family`.
Verification verify(const CalibrationTarget& target, const CalibrationResult& result,
                    const PackingFamily& family, unsigned jobs, bool quiet);

}  // namespace ddem
