#pragma once
// Export of a prepared scene to LAMMPS (the packaged Debian build: atom_style hybrid sphere bond,
// bond_style harmonic, fix nve), and reading LAMMPS's receiver histories back (docs/lammps.md).
// The one place that decides how ddem's model maps onto LAMMPS.
//
// What is exact (docs/lammps.md, term by term):
//  * Normal springs: one harmonic bond per ddem bond, E = K (r - r0)^2 with K = kn t / 2 (kn per
//    unit thickness times the thickness t, the same t as the masses), one bond type per distinct
//    rest length r0 (exact double equality, written with 17 significant digits). Harmonic bonds
//    are the finite (geometrically exact) normal law F = kn t (r0 - L).
//  * Masses: LAMMPS 2021 (Debian 12's 20220106 package) computes a sphere's mass from the data
//    file's density as 4/3 pi r^3 rho even in 2D; ddem's disc has m = rho_p pi r^2 t. The
//    density column is therefore m / (4/3 pi r^3) per atom, and the script checks the total mass
//    (LAMMPS's mass(all) against ddem's, to 1e-12) and stops if a LAMMPS version reads it
//    otherwise. Rotational inertia is not used: with kt = 0 the discs do not rotate (fix nve).
//  * Time integration: velocity Verlet (LAMMPS) and ddem's leapfrog started with
//    v_{-1/2} = v_0 - dt/2 f_0 / m give the same positions at every step; same dt, same steps.
//  * Fixed particles: atom type 2, not integrated (velocity 0). Probes: atom type 3 (mobile).
//    The initial displacement is in the data file's positions (the prepared system's x, y), the
//    rest lengths are the reference ones, so the pulse starts stressed as in ddem.
//
// What is refused (one line each, exit 2): tangential springs (kt > 0: the packaged LAMMPS has
// no bond that carries a shear force with contact-point arms) unless the approximation
// LammpsTangential::granular below is asked for (docs/lammps.md: its wave speeds agree to
// 0.2 %, its waveforms do not), DDEM particle strains (kn/Ep > 0), small-strain kinematics,
// damping, periodic cell motion, boundary velocity pulses.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "experiment/scene.hpp"

namespace ddem {

/// File names inside an export folder.
inline constexpr const char* kLammpsData = "data.lammps";
inline constexpr const char* kLammpsInput = "in.lammps";
inline constexpr const char* kLammpsDump = "probes.dump";
inline constexpr const char* kLammpsManifest = "export.json";

/// How tangential springs are exported.
enum class LammpsTangential {
  refuse,    ///< kt > 0 is an input error (the default: the export is then exact)
  /// An approximation (docs/lammps.md, measured there): pair_style granular, hooke normal with a
  /// negligible stiffness (1e-9 kn t, it only keeps the Coulomb limit open) and linear_history
  /// tangential springs kt t with mu = 1e20, no damping; every radius inflated by
  /// (max bonded gap + min unbonded gap) / 4 so that exactly the bonded pairs overlap; the mass
  /// kept (density adjusted), fix nve/sphere disc (I = m r'^2 / 2 of the inflated radius).
  /// Differences: inertia, arms (LAMMPS's kinematics use the radii, its torques the
  /// contact point), incremental history that starts unstressed (ddem's total u_t carries the
  /// initial field), a contact opened by a stretch larger than its overlap loses its spring.
  granular,
};

/// One problem per reason the scene cannot be exported, at the scene file's pointers
/// ("/material/kt_over_kn = 0.5: ...").
std::vector<Problem> lammps_export_problems(const PreparedScene& prepared,
                                            LammpsTangential tangential = LammpsTangential::refuse);

struct LammpsFiles {
  std::string data;    ///< the LAMMPS data file
  std::string input;   ///< the input script (reads kLammpsData, dumps kLammpsDump)
  std::size_t bond_types = 0;
  /// granular tangential springs only: the radius inflation (m), the smallest overlap of a
  /// bonded pair after it (m), and the bonds whose stretch in the initial field exceeds their
  /// overlap (their contact opens at once: no tangential spring there).
  double inflation = 0, min_overlap = 0;
  std::size_t bonds_opened = 0;
};

/// The data file and input script of a prepared scene (call lammps_export_problems first).
/// `header` is a comment line naming what produced them.
LammpsFiles lammps_files(const PreparedScene& prepared, const std::string& header,
                         LammpsTangential tangential = LammpsTangential::refuse);

/// The receiver histories of a LAMMPS dump written by the exported script (custom dump of
/// id xu yu vx vy, sorted by id; ids are ddem indices + 1), for `particles` in that order: ux,
/// uy (the unwrapped position minus the reference position x0, y0 of `prepared`'s system), vx,
/// vy; time = step dt. InputError (one line naming the file) for a missing or malformed dump,
/// or one that lacks a particle.
ProbeHistory read_lammps_dump(const std::string& path, const System& reference,
                              const std::vector<std::int32_t>& particles, double dt);

}  // namespace ddem
