// libFuzzer harness over every reader of a user's file (issue: reliability, fuzzing): scene,
// sample, study, calibration target, table, study journal and the LAMMPS dump that wave-compare
// reads. Each input is written to a file and handed to all seven readers, as a user would hand
// it to ddem.
//
// A finding is anything but the documented outcomes: a crash or sanitizer report (the build uses
// AddressSanitizer and UBSan), an exception other than InputError / NumericalError, or an
// InputError whose problem lines are not "one clear line per problem": empty, spanning several
// lines, or not naming a file first ("FILE: ...").
//
// Built with -DDDEM_FUZZ=ON and clang (scripts/fuzz.sh). Scenes whose sample would be large are
// skipped by the cheap filter below: the fuzzer explores the readers and their checks, not the
// running time of a random packing of 10^7 discs (which is bounded by the schema's maximums and
// kMaxParticles, and would only be reported as a timeout).
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/lammps_export.hpp"
#include "io/sample_json.hpp"
#include "io/scene_json.hpp"
#include "io/study_json.hpp"
#include "io/target_json.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/system.hpp"

namespace {

/// Largest product of the numbers >= 1 under a scene's or study's sample (its counts and tile
/// factors multiply: hex nx x ny, tile x and y; seeds and lengths left out), times a random
/// packing's area over a disc's of radius rmin, for the input to be read as a scene; larger ones
/// are still read by the other readers. An over-estimate of the disc count (other numbers >= 1,
/// such as bond_tolerance_rmin, count too). 1e5: a hex lattice that large builds in about 0.2 s under the
/// sanitizers; one of 4000 x 3000 discs, each factor within the former bound of 4000 per number,
/// took 23 s (a timeout).
constexpr double kMaxSampleProduct = 1e5;

/// The product of the numbers >= 1 in v (seeds and lengths left out) and of each random
/// packing's area / (pi rmin^2) where it does not give n_particles.
double sample_product(const nlohmann::json& v) {
  if (v.is_number()) return std::max(1.0, v.get<double>());
  double product = 1;
  if (v.is_object()) {
    const auto number = [&v](const char* key) {
      const auto it = v.find(key);
      return it != v.end() && it->is_number() ? it->get<double>() : 0.0;
    };
    const double rmin = number("rmin");
    const double area = std::max(number("lx") * number("ly"), number("length") * number("height"));
    if (rmin > 0 && area > 0 && !v.contains("n_particles"))  // a given count is counted as such
      product *= std::max(1.0, area / (3.14159 * rmin * rmin));
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string& k = it.key();
      const bool length = k == "radius" || k == "rmin" || k == "rmax" || k == "lx" || k == "ly" ||
                          k == "length" || k == "height";  // counted through the area above
      if (k.find("seed") == std::string::npos && !length) product *= sample_product(it.value());
    }
  } else if (v.is_array()) {
    for (const auto& item : v) product *= sample_product(item);
  }
  return product;
}

/// A private folder for the input file, made once per process.
const std::string& work_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/ddem-fuzz-XXXXXX";
    if (!mkdtemp(tmpl)) std::abort();
    return std::string(tmpl);
  }();
  return dir;
}

/// Whether building this document's sample is cheap (or it has none, or it is not JSON).
bool cheap_sample(const std::string& text) {
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return true;
  const auto it = doc.find("sample");
  return it == doc.end() || sample_product(*it) <= kMaxSampleProduct;
}

/// The dump reader's reference: a 4 x 4 hex cell, receivers 3 and 5 (ids 4 and 6).
const ddem::System& dump_reference() {
  static const ddem::System system = [] {
    ddem::HexLatticeParams p;
    p.radius = 1e-4;
    p.nx = 4;
    p.ny = 4;
    ddem::Material m;
    m.kn = 1e10;
    m.rho_p = 2000;
    return ddem::System(ddem::make_hex_lattice(p), m);
  }();
  return system;
}

[[noreturn]] void finding(const std::string& reader, const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING (%s): %s\n", reader.c_str(), what.c_str());
  std::abort();
}

/// Every problem line must be one non-empty line of valid UTF-8 that starts with a file name and
/// ": ".
void check_lines(const std::string& reader, const ddem::InputError& e) {
  if (e.lines().empty()) finding(reader, "InputError without a problem line");
  for (const auto& line : e.lines()) {
    if (line.empty()) finding(reader, "empty problem line");
    if (line.find('\n') != std::string::npos) finding(reader, "problem spans lines: " + line);
    const auto colon = line.find(": ");
    if (colon == std::string::npos || colon == 0)
      finding(reader, "problem line does not start with 'FILE: ': " + line);
    try {
      (void)nlohmann::json(line).dump();  // throws on a byte outside a UTF-8 character
    } catch (const nlohmann::json::exception&) {
      finding(reader, "problem line is not valid UTF-8: " + line);
    }
  }
}

template <class Read>
void read_with(const std::string& reader, Read&& read) {
  try {
    read();
  } catch (const ddem::InputError& e) {
    check_lines(reader, e);
  } catch (const ddem::NumericalError&) {
    // a documented outcome (exit 3), e.g. a generated packing that cannot be made
  } catch (const std::exception& e) {
    finding(reader, std::string("unexpected exception: ") + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string path = work_dir() + "/input.json";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!f) std::abort();
  }
  if (cheap_sample(text)) {
    read_with("scene", [&] { ddem::read_scene(path); });
    read_with("study", [&] { ddem::read_study(path); });
  }
  read_with("sample", [&] { ddem::read_sample_json(path); });
  read_with("target", [&] { ddem::read_target(path); });
  read_with("table", [&] { ddem::read_table(path); });
  read_with("journal", [&] { ddem::read_journal(path); });
  read_with("lammps dump", [&] { ddem::read_lammps_dump(path, dump_reference(), {3, 5}, 1e-8); });
  return 0;
}
