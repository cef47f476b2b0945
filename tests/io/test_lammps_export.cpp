// The LAMMPS export's files (io/lammps_export.hpp): masses, stiffnesses, bond types, groups,
// refusals, and reading a dump back. The end-to-end check against LAMMPS itself is
// tests/cli/check_lammps_export.py.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "approx.hpp"
#include "core/error.hpp"
#include "fixtures.hpp"
#include "io/lammps_export.hpp"

namespace ddem {
namespace {

PreparedScene hex_scene(double kt_over_kn, double thickness) {
  Scene s;
  s.sample = test::hex_cell(4, HexPeriodicity::y_only);
  s.material = test::dem_material(kt_over_kn);
  s.material.thickness = thickness;
  s.sample.fixed = {0};
  s.steps = 10;
  s.probes = {Probe{3, {}}, Probe{5, {}}};
  s.initial_displacement = {CosinePulse{Axis::y, 1e-6, 4e-4, 0.0}};
  return prepare_scene(std::move(s));
}

/// The lines of `section` (up to the next blank-line-separated header) of a data file.
std::vector<std::string> section(const std::string& data, const std::string& header) {
  std::istringstream in(data);
  std::string line;
  std::vector<std::string> out;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind(header, 0) == 0) {
      inside = true;
      std::getline(in, line);  // blank
      continue;
    }
    if (inside && line.empty()) break;
    if (inside) out.push_back(line);
  }
  return out;
}

TEST_CASE("lammps export: masses, K = kn t / 2, one bond type per rest length, groups") {
  const double t = 0.01;
  const PreparedScene p = hex_scene(0, t);
  REQUIRE(lammps_export_problems(p).empty());
  const LammpsFiles f = lammps_files(p, "# test");
  const System& sys = *p.system;
  const auto atoms = section(f.data, "Atoms # hybrid");
  REQUIRE(atoms.size() == sys.n_particles());
  for (const auto& line : atoms) {
    std::istringstream row(line);
    std::size_t id = 0;
    int type = 0;
    double x = 0, y = 0, z = 0, d = 0, rho = 0;
    row >> id >> type >> x >> y >> z >> d >> rho;
    const std::size_t i = id - 1;
    // LAMMPS 2021: mass = 4/3 pi r^3 rho (also in 2D) must be ddem's rho_p pi r^2 t.
    CHECK(test::close(4.0 / 3.0 * M_PI * std::pow(d / 2, 3) * rho, 2000 * M_PI * sys.r[i] * sys.r[i] * t, 1e-15));
    CHECK(x == sys.x[i]);  // 17 digits: exact
    CHECK(y == sys.y[i]);
    CHECK(type == (i == 0 ? 2 : (i == 3 || i == 5) ? 3 : 1));
  }
  const auto coeffs = section(f.data, "Bond Coeffs # harmonic");
  REQUIRE(coeffs.size() == f.bond_types);
  std::map<double, int> distinct;
  for (const double r0 : sys.r0) distinct[r0] = 1;
  CHECK(f.bond_types == distinct.size());
  for (const auto& line : coeffs) {
    std::istringstream row(line);
    int type = 0;
    double k = 0, r0 = 0;
    row >> type >> k >> r0;
    CHECK(k == 0.5 * 1e10 * t);  // E = K (L - r0)^2: F = 2 K (r0 - L) = kn t h
    CHECK(distinct.count(r0) == 1);
  }
  CHECK(section(f.data, "Bonds").size() == sys.n_bonds());
  CHECK(f.input.find("boundary s p p") != std::string::npos);
  CHECK(f.input.find("run 10\n") != std::string::npos);
  CHECK(f.input.find("fix integrate mobile nve\n") != std::string::npos);
  CHECK(f.input.find("pair_style none") != std::string::npos);
}

TEST_CASE("lammps export: kt > 0 refused unless granular, DDEM refused") {
  const PreparedScene p = hex_scene(0.5, 1);
  const auto problems = lammps_export_problems(p);
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].line().find("/material/kt_over_kn = 0.5") == 0);
  CHECK(lammps_export_problems(p, LammpsTangential::granular).empty());
  const LammpsFiles f = lammps_files(p, "# test", LammpsTangential::granular);
  // Equal touching discs: bonded gap 0; the nearest unbonded ones (second neighbours of the
  // lattice) are 2 (sqrt(3) - 1) r apart.
  CHECK(test::close(f.inflation, 0.25 * 2 * (std::sqrt(3.0) - 1) * 1e-4, 1e-9));
  CHECK(f.input.find("pair_style granular") != std::string::npos);
  CHECK(f.input.find("nve/sphere disc") != std::string::npos);

  Scene s;
  s.sample = test::hex_cell(4, HexPeriodicity::y_only);
  s.material = test::ddem_material(0, 1, 0.2, Plane::plane_strain, StrainScheme::block_jacobi);
  s.steps = 1;
  const auto ddem_problems = lammps_export_problems(prepare_scene(std::move(s)));
  REQUIRE(ddem_problems.size() == 1);
  CHECK(ddem_problems[0].line().find("/material/model = \"ddem\"") == 0);
}

TEST_CASE("lammps export: a dump read back as displacements of the probes, bad dumps refused") {
  const PreparedScene p = hex_scene(0, 1);
  const System& sys = *p.system;
  const std::string path = std::filesystem::temp_directory_path() /
                           ("ddem-test-dump-" + std::to_string(getpid()) + ".txt");
  {
    std::ofstream o(path);
    o.precision(17);
    for (int step : {0, 5}) {
      o << "ITEM: TIMESTEP\n" << step << "\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS sm pp pp\n0 1\n0 1\n0 1\n"
        << "ITEM: ATOMS id xu yu vx vy\n";
      for (int id : {2, 4, 6})
        o << id << " " << sys.x0[id - 1] + step * 1e-9 << " " << sys.y0[id - 1] - step * 2e-9 << " 1 2\n";
    }
  }
  const ProbeHistory h = read_lammps_dump(path, sys, {3, 5}, 1e-8);
  REQUIRE(h.time.size() == 2);
  CHECK(h.time[1] == 5e-8);
  CHECK(test::close(h.at(1, 0, 0), 5e-9, 1e-6));
  CHECK(test::close(h.at(1, 1, 1), -1e-8, 1e-6));
  CHECK(h.at(0, 1, 3) == 2);
  CHECK_THROWS_AS(read_lammps_dump(path, sys, {3, 6}, 1e-8), InputError);  // particle 7 absent
  { std::ofstream o(path); o << "garbage\n"; }
  CHECK_THROWS_AS(read_lammps_dump(path, sys, {3}, 1e-8), InputError);
  // A timestep or atom count that is no integer in range: an InputError naming the line, never
  // std::stoll's invalid_argument / out_of_range (an internal error).
  const std::string header = "ITEM: TIMESTEP\n";
  for (const std::string& bad :
       {header + "not a number\n", header + "99999999999999999999999\n", header + "-3\n",
        header + "0\nITEM: NUMBER OF ATOMS\nmany\n", header + "0\nITEM: NUMBER OF ATOMS\n-1\n",
        header + "0\nITEM: NUMBER OF ATOMS\n18446744073709551615\n", header + "0 1\n"}) {
    INFO(bad);
    { std::ofstream o(path); o << bad; }
    try {
      read_lammps_dump(path, sys, {3}, 1e-8);
      FAIL("a bad dump was read");
    } catch (const InputError& e) {
      REQUIRE(e.lines().size() == 1);
      CHECK_THAT(e.lines()[0], Catch::StartsWith(path + ":") && Catch::Contains("expected the"));
    }
  }
  // Frames whose steps do not increase, a receiver twice in one frame (another one missing), a
  // value that is not a finite number (a LAMMPS run that blew up): refused, naming the line.
  const auto frame = [&](int step, const std::string& atoms, int count) {
    return "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(count) +
           "\nITEM: BOX BOUNDS sm pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id xu yu vx vy\n" + atoms;
  };
  const std::string atoms = "4 0 0 0 0\n6 0 0 0 0\n";
  for (const auto& [bad, why] : std::vector<std::pair<std::string, std::string>>{
           {frame(5, atoms, 2) + frame(5, atoms, 2), ":13: timestep 5 after 5: the steps of a dump increase"},
           {frame(0, atoms, 2) + frame(-0, atoms, 2), "timestep 0 after 0"},
           {frame(0, "4 0 0 0 0\n4 0 0 0 0\n", 2), ":11: atom 4 appears twice in step 0"},
           {frame(0, "4 0 0 nan 0\n6 0 0 0 0\n", 2), ":10 = \"4 0 0 nan 0\": expected an atom line"},
           {frame(0, "4 0 1e999 0 0\n6 0 0 0 0\n", 2), "expected an atom line, id xu yu vx vy (finite numbers)"},
           {frame(0, "4 0 0 0\n6 0 0 0 0\n", 2), "expected an atom line"}}) {
    INFO(bad);
    { std::ofstream o(path); o << bad; }
    try {
      read_lammps_dump(path, sys, {3, 5}, 1e-8);
      FAIL("a bad dump was read");
    } catch (const InputError& e) {
      REQUIRE(e.lines().size() == 1);
      CHECK_THAT(e.lines()[0], Catch::StartsWith(path + ":") && Catch::Contains(why));
    }
  }
  { std::ofstream o(path); o << frame(0, atoms, 2) + frame(7, atoms, 2); }
  CHECK(read_lammps_dump(path, sys, {3, 5}, 1e-8).time.size() == 2);  // the frames above, well formed
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(read_lammps_dump(path, sys, {3}, 1e-8), Catch::Contains("run LAMMPS"));
  // A pipe in the dump's place is refused, not opened (which would wait for a writer forever).
  REQUIRE(::mkfifo(path.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(read_lammps_dump(path, sys, {3}, 1e-8), Catch::Contains("not a regular file"));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ddem
