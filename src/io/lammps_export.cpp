#include "io/lammps_export.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "sample/gaps.hpp"

namespace ddem {
namespace {

// 17 significant digits: every double survives the round trip through the text files.
std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::vector<Problem> lammps_export_problems(const PreparedScene& prepared, LammpsTangential tangential) {
  const Scene& s = prepared.scene;
  const Material& m = s.material;
  std::vector<Problem> out;
  if (m.kt > 0 && tangential == LammpsTangential::refuse)
    out.push_back({"/material/kt_over_kn", format_number(m.kt / m.kn),
                   "the exact LAMMPS export carries normal springs only (kt = 0): the packaged "
                   "LAMMPS has no bond with a tangential spring; --tangential granular exports an "
                   "approximation (docs/lammps.md)"});
  if (m.kt > 0 && tangential == LammpsTangential::granular) {
    const BondGaps g = bond_gaps(s.sample);
    if (!(g.min_unbonded > g.max_bonded))
      out.push_back({"/sample", "",
                     "--tangential granular needs every bonded pair closer than every unbonded one (largest bonded gap " +
                         format_number(g.max_bonded) + " m, smallest unbonded gap " + format_number(g.min_unbonded) +
                         " m)"});
  }
  if (m.model == Model::ddem)
    out.push_back({"/material/model", "\"ddem\"",
                   "DDEM particle strains (kn/Ep > 0) have no LAMMPS counterpart; export a DEM scene (docs/lammps.md)"});
  if (m.kinematics == Kinematics::small_strain)
    out.push_back({"/material/kinematics", "\"small_strain\"",
                   "LAMMPS bonds are geometrically exact; export a scene with finite kinematics"});
  if (s.local_damping > 0) out.push_back({"/damping", "", "the LAMMPS export runs undamped scenes only"});
  if (!s.cell_motion.empty()) out.push_back({"/boundary/cell_motion", "", "a prescribed cell motion is not exported"});
  if (s.velocity_pulse)
    out.push_back({"/boundary/velocity_pulse", "",
                   "a boundary velocity pulse is not exported; use an initial displacement pulse"});
  return out;
}

LammpsFiles lammps_files(const PreparedScene& prepared, const std::string& header,
                         LammpsTangential tangential) {
  const System& sys = *prepared.system;
  const std::size_t n = sys.n_particles();
  LammpsFiles files;
  const bool granular = tangential == LammpsTangential::granular && sys.kt > 0;
  if (granular) {
    const BondGaps g = bond_gaps(prepared.scene.sample);
    files.inflation = 0.25 * (g.max_bonded + g.min_unbonded);
    files.min_overlap = 2 * files.inflation - g.max_bonded;
    for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
      double dx = 0, dy = 0, rx = 0, ry = 0;
      sys.branch(b, dx, dy);
      const Bond bond{sys.bi[b], sys.bj[b], sys.img_x[b], sys.img_y[b], sys.r0[b]};
      reference_branch(prepared.scene.sample, bond, rx, ry);
      const double overlap = sys.r[static_cast<std::size_t>(sys.bi[b])] +
                             sys.r[static_cast<std::size_t>(sys.bj[b])] + 2 * files.inflation -
                             std::hypot(rx, ry);
      if (std::hypot(dx, dy) - std::hypot(rx, ry) >= overlap) ++files.bonds_opened;
    }
  }
  const double inflate = files.inflation;
  // Bond types: one per distinct rest length, in order of first appearance.
  std::map<double, std::size_t> type_of;
  std::vector<double> type_r0;
  std::vector<std::size_t> bond_type(sys.n_bonds());
  double r0_max = 0;
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    const auto [it, added] = type_of.emplace(sys.r0[b], type_r0.size() + 1);
    if (added) type_r0.push_back(sys.r0[b]);
    bond_type[b] = it->second;
    r0_max = std::max(r0_max, sys.r0[b]);
  }
  files.bond_types = type_r0.size();
  std::vector<std::uint8_t> probe(n, 0);
  for (const auto p : prepared.probe_particles) probe[static_cast<std::size_t>(p)] = 1;
  double rmax = 0, total_mass = 0;
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, sys.r[i] + inflate);
    total_mass += sys.mass[i];
  }
  const Box& box = sys.box;

  std::ostringstream d;
  d << header << "\n\n"
    << n << " atoms\n" << sys.n_bonds() << " bonds\n3 atom types\n" << files.bond_types
    << " bond types\n\n";
  // Walled axes: the box is shrink-wrapped by the script ("s"); the bounds here only need to
  // contain the discs. Periodic axes: the sample's own period.
  auto bounds = [&](double lo, double hi, bool periodic, const std::vector<double>& c,
                    const char* name) {
    if (!periodic) {
      lo = std::min(lo, *std::min_element(c.begin(), c.end()) - rmax);
      hi = std::max(hi, *std::max_element(c.begin(), c.end()) + rmax);
    }
    d << g17(lo) << " " << g17(hi) << " " << name << "lo " << name << "hi\n";
  };
  bounds(box.xlo, box.xhi, box.periodic_x, sys.x, "x");
  bounds(box.ylo, box.yhi, box.periodic_y, sys.y, "y");
  d << g17(-2 * rmax) << " " << g17(2 * rmax) << " zlo zhi\n\n";
  // Per-type masses are unused (per-atom masses win) but hybrid styles want them set.
  d << "Masses\n\n1 1\n2 1\n3 1\n\n";
  d << "Bond Coeffs # harmonic\n\n";  // K = kn t / 2 (N/m), r0 (m)
  for (std::size_t t = 0; t < type_r0.size(); ++t)
    d << t + 1 << " " << g17(0.5 * sys.kn) << " " << g17(type_r0[t]) << "\n";
  // hybrid sphere bond: id type x y z diameter density molecule
  d << "\nAtoms # hybrid\n\n";
  for (std::size_t i = 0; i < n; ++i) {
    const int type = sys.fixed[i] ? 2 : probe[i] ? 3 : 1;
    const double r = sys.r[i] + inflate;
    const double density = sys.mass[i] / (4.0 / 3.0 * M_PI * r * r * r);
    d << i + 1 << " " << type << " " << g17(sys.x[i]) << " " << g17(sys.y[i]) << " 0 "
      << g17(2 * r) << " " << g17(density) << " 0\n";
  }
  bool moving = false;
  for (std::size_t i = 0; i < n && !moving; ++i) moving = sys.vx[i] != 0 || sys.vy[i] != 0;
  if (moving) {
    // The prepared system holds the full-step initial velocities (the stepper shifts them).
    d << "\nVelocities\n\n";
    for (std::size_t i = 0; i < n; ++i)
      d << i + 1 << " " << g17(sys.fixed[i] ? 0.0 : sys.vx[i]) << " "
        << g17(sys.fixed[i] ? 0.0 : sys.vy[i]) << " 0 0 0 0\n";
  }
  d << "\nBonds\n\n";
  for (std::size_t b = 0; b < sys.n_bonds(); ++b)
    d << b + 1 << " " << bond_type[b] << " " << sys.bi[b] + 1 << " " << sys.bj[b] + 1 << "\n";
  files.data = d.str();

  const std::int64_t every = std::max<std::int64_t>(1, prepared.scene.probe_every);
  std::ostringstream in;
  in << header << "\n"
     << "# Serial: lmp -in in.lammps      Parallel: mpirun -np N lmp -in in.lammps\n"
     << "# Another dump file: lmp -in in.lammps -var dump FILE\n"
     << "variable dump index " << kLammpsDump << "\n"
     << "units si\n"
     << "dimension 2\n"
     << "boundary " << (box.periodic_x ? "p" : "s") << " " << (box.periodic_y ? "p" : "s")
     << " p\n"
     << "atom_style hybrid sphere bond\n"
     << "atom_modify map array\n"
     << "bond_style harmonic\n"
     << "read_data " << kLammpsData << "\n"
     << "# Ghost atoms out to twice the longest rest length so every bond's partner is known on\n"
     << "# every MPI rank. A periodic bonded network cannot have\n"
     << "# consistent image flags (LAMMPS warns \"Inconsistent image flags\"): harmless, bonds\n"
     << "# use the minimum image.\n"
     << (granular ? "" : "pair_style none\n")
     << "neighbor " << g17(0.1 * r0_max) << " bin\n"
     << "comm_modify cutoff " << g17(2 * r0_max) << (granular ? " vel yes" : "") << "\n";
  if (granular)
    in << "# APPROXIMATE tangential springs (ddem export --tangential granular; docs/lammps.md):\n"
       << "# granular contacts of the bonded pairs (radii inflated by " << g17(inflate)
       << " m so that exactly they overlap), hooke normal of negligible stiffness,\n"
       << "# linear_history tangential kt t, friction without limit, no damping.\n"
       << "pair_style granular\n"
       << "pair_coeff * * hooke " << g17(1e-9 * sys.kn) << " 0 tangential linear_history "
       << g17(sys.kt) << " 0 1e20 damping velocity\n"
       << "special_bonds lj 1 1 1\n";
  else
    in << "special_bonds lj 0 1 1  # bonds only: no pair forces\n";
  in << "group mobile type 1 3\n"
     << "group fixed type 2\n"
     << "group probes type 3\n"
     << "# ddem's masses m = rho_p pi r^2 t are in the density column (LAMMPS: 4/3 pi r^3 rho).\n"
     << "variable mass_expected equal " << g17(total_mass) << "\n"
     << "variable mass_error equal abs(mass(all)/v_mass_expected-1)\n"
     << "if \"${mass_error} > 1e-12\" then &\n"
     << "  \"print 'ddem export: LAMMPS read the masses differently (relative error "
        "${mass_error}); see docs/lammps.md'\" \"quit 1\"\n"
     << "velocity fixed set 0 0 0\n"
     << (granular ? "fix integrate mobile nve/sphere disc\n" : "fix integrate mobile nve\n")
     << "fix plane all enforce2d\n"
     << "timestep " << g17(prepared.dt) << "\n"
     << "dump probes probes custom " << every << " ${dump} id xu yu vx vy\n"
     << "dump_modify probes format float %.17g sort id\n"
     << "thermo " << std::max<std::int64_t>(1, prepared.steps / 10) << "\n"
     << "run " << prepared.steps << "\n";
  files.input = in.str();
  return files;
}

ProbeHistory read_lammps_dump(const std::string& path, const System& reference,
                              const std::vector<std::int32_t>& particles, double dt) {
  // Streamed, so not through read_input_text's size limit (a long run's dump is large); a FIFO
  // or device is refused before it is opened.
  std::error_code exists_error;
  if (std::filesystem::exists(path, exists_error))
    require_regular_file(path, "the dump file LAMMPS wrote");
  std::ifstream f(path);
  if (!f) throw InputError(file_problem(path, "cannot open (run LAMMPS in the export folder first)"));
  std::vector<std::int64_t> slot(reference.n_particles() + 1, -1);
  for (std::size_t k = 0; k < particles.size(); ++k) slot[static_cast<std::size_t>(particles[k]) + 1] = static_cast<std::int64_t>(k);
  ProbeHistory h;
  h.particles = particles;
  h.quantities = {"ux", "uy", "vx", "vy"};
  const std::size_t np = particles.size();
  std::string line;
  std::size_t line_no = 0;
  auto fail = [&](const std::string& why) -> void {
    throw InputError(Problem{std::to_string(line_no), "", why, path});
  };
  auto next = [&]() {
    if (!std::getline(f, line)) return false;
    ++line_no;
    return true;
  };
  // A line holding one integer in [0, hi] (surrounding blanks allowed), else a problem naming it.
  auto integer_line = [&](const char* what, long long hi) {
    const auto first = line.find_first_not_of(" \t\r");
    const auto last = line.find_last_not_of(" \t\r");
    long long v = -1;
    const char* b = line.data() + (first == std::string::npos ? line.size() : first);
    const char* e = line.data() + (last == std::string::npos ? line.size() : last + 1);
    const auto [end, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || end != e || v < 0 || v > hi)
      throw InputError(Problem{std::to_string(line_no), display_value(nlohmann::json(line)),
                               std::string("expected ") + what + ", an integer in [0, " + std::to_string(hi) + "]", path});
    return v;
  };
  long long last_step = -1;
  std::vector<char> got(np);
  while (next()) {
    if (line.rfind("ITEM: TIMESTEP", 0) != 0) fail("expected ITEM: TIMESTEP");
    if (!next()) fail("truncated");
    const long long step = integer_line("the timestep", kMaxSteps);
    if (step <= last_step)
      fail("timestep " + std::to_string(step) + " after " + std::to_string(last_step) +
           ": the steps of a dump increase");
    last_step = step;
    if (!next() || line.rfind("ITEM: NUMBER OF ATOMS", 0) != 0) fail("expected ITEM: NUMBER OF ATOMS");
    if (!next()) fail("truncated");
    const auto count = static_cast<std::size_t>(
        integer_line("the number of atoms (at most the export's)", static_cast<long long>(reference.n_particles())));
    if (!next() || line.rfind("ITEM: BOX BOUNDS", 0) != 0) fail("expected ITEM: BOX BOUNDS");
    for (int k = 0; k < 3; ++k)
      if (!next()) fail("truncated");
    if (!next() || line != "ITEM: ATOMS id xu yu vx vy") fail("expected ITEM: ATOMS id xu yu vx vy");
    h.time.push_back(static_cast<double>(step) * dt);
    const std::size_t base = h.values.size();
    h.values.resize(base + np * 4, std::nan(""));
    std::size_t seen = 0;
    std::fill(got.begin(), got.end(), 0);
    for (std::size_t a = 0; a < count; ++a) {
      if (!next()) fail("truncated");
      std::istringstream row(line);
      long long id = 0;
      double xu = 0, yu = 0, vx = 0, vy = 0;
      if (!(row >> id >> xu >> yu >> vx >> vy) || !std::isfinite(xu) || !std::isfinite(yu) ||
          !std::isfinite(vx) || !std::isfinite(vy))
        throw InputError(Problem{std::to_string(line_no), display_value(nlohmann::json(line)),
                                 "expected an atom line, id xu yu vx vy (finite numbers)", path});
      if (id < 1 || static_cast<std::size_t>(id) >= slot.size() || slot[static_cast<std::size_t>(id)] < 0) continue;
      const std::size_t i = static_cast<std::size_t>(id - 1);
      const auto k = static_cast<std::size_t>(slot[static_cast<std::size_t>(id)]);
      if (got[k]) fail("atom " + std::to_string(id) + " appears twice in step " + std::to_string(step));
      got[k] = 1;
      double* v = &h.values[base + 4 * k];
      v[0] = xu - reference.x0[i];
      v[1] = yu - reference.y0[i];
      v[2] = vx;
      v[3] = vy;
      ++seen;
    }
    if (seen != np)
      fail("step " + std::to_string(step) + " holds " + std::to_string(seen) + " of the " +
           std::to_string(np) + " probes (not this export's dump?)");
  }
  if (h.time.empty()) throw InputError(file_problem(path, "empty dump"));
  return h;
}

}  // namespace ddem
