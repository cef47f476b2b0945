#include "io/sample_json.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <limits>
#include <sstream>
#include <tuple>

#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "io/json_schema.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"

namespace ddem {
namespace {

using nlohmann::json;

// Keys of a sample file that carry the sample itself; every other key of schemas/sample.schema.json
// is extra information (sample_json_extra_keys), and "stats" is written by ddem and ignored.
constexpr const char* kStructuralKeys[] = {"box",         "particles",   "bonds", "bond_r0",
                                           "bond_yimage", "bond_ximage", "fixed", "origin"};
constexpr const char* kIgnoredKey = "stats";

template <std::size_t N>
bool in(const char* const (&keys)[N], const std::string& k) {
  return std::any_of(std::begin(keys), std::end(keys), [&](const char* s) { return k == s; });
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// Collects the semantic problems the schema cannot state; raise() reports them (capped).
class Problems {
 public:
  explicit Problems(std::string file) : file_(std::move(file)) {}
  void add(const std::string& pointer, const json* value, const std::string& rule) {
    if (found_.size() > kMaxProblemLines) {  // capped() counts the rest; keep none of them
      ++dropped_;
      return;
    }
    found_.push_back({pointer.empty() ? "/" : pointer, value ? display_value(*value) : "", rule, ""});
  }
  void add(const std::string& pointer, const json& value, const std::string& rule) {
    add(pointer, &value, rule);
  }
  bool empty() const { return found_.empty(); }
  [[noreturn]] void raise() {
    found_.resize(found_.size() + dropped_);  // counted, not listed
    throw capped(std::move(found_), file_);
  }

 private:
  std::string file_;
  std::vector<Problem> found_;
  std::size_t dropped_ = 0;
};

std::string idx(const std::string& base, std::size_t k) {
  return base + "/" + std::to_string(k);
}

/// An integer the schema has bounded (it may be written 2.0), as an int64.
std::int64_t integer(const json& v) { return static_cast<std::int64_t>(v.get<double>()); }

/// Reads an image array (bond_ximage / bond_yimage: -1, 0 or 1 by the schema); absent means all 0.
std::vector<std::int8_t> read_images(const json& doc, const char* key, const char* axis,
                                     bool periodic, std::size_t n_bonds, Problems& pr,
                                     std::vector<char>& bond_ok) {
  std::vector<std::int8_t> img(n_bonds, 0);
  const auto it = doc.find(key);
  if (it == doc.end()) return img;
  const std::string base = std::string("/") + key;
  if (it->size() != n_bonds) {
    pr.add(base, nullptr,
           "has " + std::to_string(it->size()) + " entries, /bonds has " + std::to_string(n_bonds));
    std::fill(bond_ok.begin(), bond_ok.end(), 0);
    return img;
  }
  for (std::size_t k = 0; k < n_bonds; ++k) {
    const json& v = (*it)[k];
    const auto m = integer(v);
    if (m != 0 && !periodic) {
      pr.add(idx(base, k), v, std::string("must be 0: the box is not periodic in ") + axis);
      bond_ok[k] = 0;
      continue;
    }
    img[k] = static_cast<std::int8_t>(m);
  }
  return img;
}

/// Appends a shortest round-trip decimal of v (valid JSON; -0 kept as -0.0).
void put(std::string& out, double v) {
  if (v == 0 && std::signbit(v)) {
    out += "-0.0";
    return;
  }
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

template <class T, class Put>
void put_scalar_array(std::string& out, const char* key, const std::vector<T>& v, Put&& put_one,
                      std::size_t per_line) {
  out += "  \"";
  out += key;
  out += "\": [";
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k > 0) out += ',';
    if (k % per_line == 0) out += "\n    ";
    put_one(out, v[k]);
  }
  out += v.empty() ? "],\n" : "\n  ],\n";
}

}  // namespace

std::vector<std::string> sample_json_extra_keys() {
  std::vector<std::string> out;
  const json sch = schema("sample");
  for (const auto& [k, v] : sch["properties"].items())
    if (!in(kStructuralKeys, k) && k != kIgnoredKey) out.push_back(k);
  return out;
}

Sample sample_from_json(const json& doc, const std::string& file) {
  // Structure, types and per-value limits: the schema (one validation path for every file).
  check_schema(doc, "sample", file);

  // What the schema cannot state.
  Problems pr(file);
  Sample s;
  const json& b = doc["box"];
  s.box = Box{b["xlo"].get<double>(),     b["xhi"].get<double>(),     b["ylo"].get<double>(),
              b["yhi"].get<double>(),     b["periodic_x"].get<bool>(), b["periodic_y"].get<bool>()};
  const Box& box = s.box;
  bool box_ok = true;
  if (!(box.xhi > box.xlo)) {
    pr.add("/box/xhi", b["xhi"], "must be > /box/xlo = " + format_number(box.xlo));
    box_ok = false;
  }
  if (!(box.yhi > box.ylo)) {
    pr.add("/box/yhi", b["yhi"], "must be > /box/ylo = " + format_number(box.ylo));
    box_ok = false;
  }

  // Particles: centres inside the box.
  const json& parts = doc["particles"];
  const std::size_t n = parts.size();
  std::vector<char> part_ok(n, 1);
  s.x.resize(n);
  s.y.resize(n);
  s.r.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const json& e = parts[i];
    s.x[i] = e[0];
    s.y[i] = e[1];
    s.r[i] = e[2];
    if (!box_ok) continue;
    const std::string ptr = idx("/particles", i);
    auto check = [&](int c, double v, double lo, double hi, bool periodic, const char* axis) {
      if (v >= lo && (periodic ? v < hi : v <= hi)) return;
      pr.add(idx(ptr, static_cast<std::size_t>(c)), e[static_cast<std::size_t>(c)],
             std::string("centre must lie in the box ") + axis + " range [" + format_number(lo) +
                 ", " + format_number(hi) + (periodic ? ") (periodic: wrapped)" : "]"));
      part_ok[i] = 0;
    };
    check(0, s.x[i], box.xlo, box.xhi, box.periodic_x, "x");
    check(1, s.y[i], box.ylo, box.yhi, box.periodic_y, "y");
  }

  // Bonds: ends among the particles and distinct; one rest length and image per bond.
  const json& bonds = doc["bonds"];
  const std::size_t nb = bonds.size();
  std::vector<char> bond_ok(nb, 1);
  s.bonds.assign(nb, Bond{});
  const auto index_hi = static_cast<std::int64_t>(n);
  const std::string range = "particle index out of range [0, " + std::to_string(n) + ")";
  for (std::size_t k = 0; k < nb; ++k) {
    const json& e = bonds[k];
    const std::string ptr = idx("/bonds", k);
    const std::int64_t ij[2] = {integer(e[0]), integer(e[1])};
    for (std::size_t c = 0; c < 2; ++c) {
      if (ij[c] >= index_hi) {
        pr.add(idx(ptr, c), e[c], range);
        bond_ok[k] = 0;
      }
    }
    if (bond_ok[k] && ij[0] == ij[1]) {
      pr.add(ptr, e, "a bond must join two different particles");
      bond_ok[k] = 0;
    }
    if (bond_ok[k]) {
      s.bonds[k].i = static_cast<std::int32_t>(ij[0]);
      s.bonds[k].j = static_cast<std::int32_t>(ij[1]);
    }
  }
  const json& r0 = doc["bond_r0"];
  if (r0.size() != nb) {
    pr.add("/bond_r0", nullptr,
           "has " + std::to_string(r0.size()) + " entries, /bonds has " + std::to_string(nb));
    std::fill(bond_ok.begin(), bond_ok.end(), 0);
  } else {
    for (std::size_t k = 0; k < nb; ++k) s.bonds[k].r0 = r0[k];
  }
  const auto imx = read_images(doc, "bond_ximage", "x", box.periodic_x, nb, pr, bond_ok);
  const auto imy = read_images(doc, "bond_yimage", "y", box.periodic_y, nb, pr, bond_ok);
  for (std::size_t k = 0; k < nb; ++k) {
    s.bonds[k].img_x = imx[k];
    s.bonds[k].img_y = imy[k];
  }

  // Stress free, each pair once.
  std::vector<std::tuple<std::int32_t, std::int32_t, std::size_t>> pairs;
  pairs.reserve(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    if (!bond_ok[k]) continue;
    const Bond& bd = s.bonds[k];
    pairs.emplace_back(std::min(bd.i, bd.j), std::max(bd.i, bd.j), k);
    if (!box_ok || !part_ok[static_cast<std::size_t>(bd.i)] ||
        !part_ok[static_cast<std::size_t>(bd.j)])
      continue;
    double dx, dy;
    reference_branch(s, bd, dx, dy);
    const double d = std::sqrt(dx * dx + dy * dy);
    if (!(std::abs(d - bd.r0) <= kStressFreeRel * bd.r0))
      pr.add(idx("/bond_r0", k), r0[k],
             "must equal the reference centre distance " + format_number(d) +
                 " of bond [i, j] with its images (stress free, to 1e-9 relative)");
  }
  std::sort(pairs.begin(), pairs.end());
  for (std::size_t a = 1; a < pairs.size(); ++a) {
    const auto& [i0, j0, k0] = pairs[a - 1];
    const auto& [i1, j1, k1] = pairs[a];
    if (i0 == i1 && j0 == j1)
      pr.add(idx("/bonds", k1), bonds[k1], "same pair as /bonds/" + std::to_string(k0));
  }

  // Fixed particles: among the particles, each once.
  const json& fx = doc["fixed"];
  std::vector<std::pair<std::int64_t, std::size_t>> seen;
  for (std::size_t k = 0; k < fx.size(); ++k) {
    const auto v = integer(fx[k]);
    if (v >= index_hi)
      pr.add(idx("/fixed", k), fx[k], range);
    else
      seen.emplace_back(v, k);
  }
  std::sort(seen.begin(), seen.end());
  for (std::size_t a = 0; a < seen.size(); ++a) {
    if (a > 0 && seen[a].first == seen[a - 1].first) {
      pr.add(idx("/fixed", seen[a].second), fx[seen[a].second],
             "duplicate of /fixed/" + std::to_string(seen[a - 1].second));
      continue;
    }
    s.fixed.push_back(static_cast<std::int32_t>(seen[a].first));
  }

  s.origin = doc.contains("origin") ? doc["origin"].get<std::string>() : "file " + file;

  if (!pr.empty()) pr.raise();
  normalise_bonds(s);
  // Safety net: the checks above are meant to imply every invariant of check_sample.
  const auto left = check_sample(s);
  if (!left.empty()) throw InputError(left).within("").in_file(file);
  return s;
}

Sample read_sample_json(const std::string& path, json* fingerprint) {
  return sample_from_json(read_json_file(path, fingerprint), path);
}

void write_sample_json(const Sample& s, const std::string& path, const json& extra) {
  {
    std::vector<Problem> problems;
    for (Problem p : check_sample(s)) {
      p.rule = "cannot write an invalid sample: " + p.rule;
      problems.push_back(std::move(p));
    }
    if (!extra.is_null() && !extra.is_object()) {
      problems.push_back({"/extra", display_value(extra), "must be a JSON object"});
    } else if (extra.is_object()) {
      const auto keys = sample_json_extra_keys();
      for (const auto& [k, v] : extra.items())
        if (std::find(keys.begin(), keys.end(), k) == keys.end())
          problems.push_back({"/extra/" + escape_token(k), display_value(v),
                              "not a sample file key; expected one of: " + join(keys)});
    }
    if (!problems.empty()) throw InputError(problems).within("").in_file(path);
  }

  const SampleStats st = compute_stats(s);
  json stats = {{"n_particles", st.n_particles},
                {"n_bonds", st.n_bonds},
                {"solid_fraction", st.solid_fraction},
                {"porosity", st.porosity},
                {"mean_coordination", st.mean_coordination},
                {"n_under_two_bonds", st.under_two_bonds.size()},
                {"under_two_bonds", st.under_two_bonds},
                {"mean_overlap_rel_smaller_radius", st.mean_overlap_rel},
                {"max_overlap_rel_smaller_radius", st.max_overlap_rel}};

  std::string out;
  out.reserve(64 * s.size() + 48 * s.bonds.size() + 4096);
  out += "{\n";
  bool has_units = false;
  if (extra.is_object()) {
    for (const auto& [k, v] : extra.items()) {  // sorted by key (nlohmann::json's std::map)
      has_units = has_units || k == "units";
      out += "  " + json_text(json(k)) + ": " + json_text(v) + ",\n";
    }
  }
  out += "  \"origin\": " + json_text(json(s.origin)) + ",\n";
  if (!has_units) out += "  \"units\": \"SI (m)\",\n";
  out += "  \"box\": {\"xlo\": ";
  put(out, s.box.xlo);
  out += ", \"xhi\": ";
  put(out, s.box.xhi);
  out += ", \"ylo\": ";
  put(out, s.box.ylo);
  out += ", \"yhi\": ";
  put(out, s.box.yhi);
  out += std::string(", \"periodic_x\": ") + (s.box.periodic_x ? "true" : "false") +
         ", \"periodic_y\": " + (s.box.periodic_y ? "true" : "false") + "},\n";

  out += "  \"particles\": [";
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += i > 0 ? ",\n    [" : "\n    [";
    put(out, s.x[i]);
    out += ", ";
    put(out, s.y[i]);
    out += ", ";
    put(out, s.r[i]);
    out += ']';
  }
  out += s.size() > 0 ? "\n  ],\n" : "],\n";

  out += "  \"bonds\": [";
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    out += k > 0 ? ",\n    [" : "\n    [";
    out += std::to_string(s.bonds[k].i) + ", " + std::to_string(s.bonds[k].j) + "]";
  }
  out += s.bonds.empty() ? "],\n" : "\n  ],\n";

  std::vector<double> r0(s.bonds.size());
  std::vector<int> ix(s.bonds.size()), iy(s.bonds.size());
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    r0[k] = s.bonds[k].r0;
    ix[k] = s.bonds[k].img_x;
    iy[k] = s.bonds[k].img_y;
  }
  const auto put_int = [](std::string& o, int v) { o += std::to_string(v); };
  const auto put_double = [](std::string& o, double v) { put(o, v); };
  put_scalar_array(out, "bond_r0", r0, put_double, 4);
  put_scalar_array(out, "bond_ximage", ix, put_int, 20);
  put_scalar_array(out, "bond_yimage", iy, put_int, 20);
  put_scalar_array(
      out, "fixed", s.fixed, [](std::string& o, std::int32_t v) { o += std::to_string(v); }, 16);
  out += "  \"stats\": " + json_text(stats) + "\n}\n";
  write_text_file(path, out);
}

}  // namespace ddem

namespace ddem {

SampleSpec read_sample_spec(const json& js, const std::string& file, const std::string& base_dir,
                            json& files) {
  SampleSpec spec;
  if (js.contains("file")) {
    std::filesystem::path p(js["file"].get<std::string>());
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    const std::string path = p.lexically_normal().string();
    GivenSample g;
    json print;
    g.sample = std::make_shared<const Sample>(read_referenced(
        file, "/sample/file", js["file"], path, [&] { return read_sample_json(path, &print); }));
    g.source = path;
    g.sha256 = print["sha256"];
    files.push_back(std::move(print));
    spec.source = std::move(g);
  } else if (js.contains("hex")) {
    const json& h = js["hex"];
    HexLatticeParams hp;
    hp.nx = h["nx"];
    hp.ny = h["ny"];
    hp.radius = h["radius"];
    hp.periodicity = *parse_hex_periodicity(h["periodic"].get<std::string>());
    spec.source = hp;
  } else {
    const json& r = js["random"];
    RandomPackingParams rp;
    rp.rmin = r["rmin"];
    rp.rmax = r["rmax"];
    rp.lx = r["lx"];
    rp.ly = r["ly"];
    rp.porosity = r["porosity"];
    rp.periodic_x = r["periodic_x"];
    rp.periodic_y = r["periodic_y"];
    rp.seed = r["seed"].get<std::uint64_t>();
    rp.n_particles = r["n_particles"].get<std::size_t>();
    rp.fit = *parse_porosity_fit(r["fit"].get<std::string>());
    rp.bond_tolerance_rmin = r["bond_tolerance_rmin"];
    spec.source = rp;
  }
  if (js.contains("tile")) {
    spec.tile_x = js["tile"][0];
    spec.tile_y = js["tile"][1];
  }
  return spec;
}

Sample build_sample(const SampleSpec& spec, const std::string& file, const std::string& pointer,
                    const ProgressLine& progress) {
  try {
    return make_sample(spec, progress);
  } catch (const InputError& e) {
    throw e.within(pointer).in_file(file);
  }
}

}  // namespace ddem
