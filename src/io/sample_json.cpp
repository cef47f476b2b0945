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
#include "io/provenance.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"

namespace ddem {
namespace {

using nlohmann::json;

// Key tables: the one place that says what a sample file may contain.
constexpr const char* kStructuralKeys[] = {"box",         "particles",   "bonds", "bond_r0",
                                           "bond_yimage", "bond_ximage", "fixed", "origin"};
constexpr const char* kExtraKeys[] = {"description", "units",      "rho_particle",
                                      "rmin",        "rmax",       "bond_tolerance_gap_m",
                                      "bond_rule",   "fixed_rule", "provenance"};
constexpr const char* kReadOnlyIgnoredKeys[] = {"stats"};  // written by us, ignored on reading
constexpr const char* kBoxKeys[] = {"xlo", "xhi", "ylo", "yhi", "periodic_x", "periodic_y"};

constexpr std::size_t kMaxProblems = 100;
constexpr std::size_t kMaxValueChars = 60;

template <std::size_t N>
bool in(const char* const (&keys)[N], const std::string& k) {
  return std::any_of(std::begin(keys), std::end(keys), [&](const char* s) { return k == s; });
}

std::vector<std::string> top_level_keys() {
  std::vector<std::string> out(std::begin(kStructuralKeys), std::end(kStructuralKeys));
  out.insert(out.end(), std::begin(kExtraKeys), std::end(kExtraKeys));
  out.insert(out.end(), std::begin(kReadOnlyIgnoredKeys), std::end(kReadOnlyIgnoredKeys));
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string show(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > kMaxValueChars) s = s.substr(0, kMaxValueChars - 3) + "...";
  return s;
}

/// Collects "FILE: /pointer = value: rule" lines, at most kMaxProblems of them.
class Problems {
 public:
  explicit Problems(std::string file) : file_(std::move(file)) {}
  void add(const std::string& pointer, const json* value, const std::string& rule) {
    if (lines_.size() >= kMaxProblems) {
      ++dropped_;
      return;
    }
    std::string line = file_ + ": " + (pointer.empty() ? "/" : pointer);
    if (value) line += " = " + show(*value);
    lines_.push_back(line + ": " + rule);
  }
  void add(const std::string& pointer, const json& value, const std::string& rule) {
    add(pointer, &value, rule);
  }
  bool empty() const { return lines_.empty(); }
  [[noreturn]] void raise() {
    if (dropped_ > 0)
      lines_.push_back(file_ + ": ... and " + std::to_string(dropped_) + " more problems");
    throw InputError(lines_);
  }

 private:
  std::string file_;
  std::vector<std::string> lines_;
  std::size_t dropped_ = 0;
};

std::string idx(const std::string& base, std::size_t k) {
  return base + "/" + std::to_string(k);
}

bool get_number(const json& v, const std::string& ptr, Problems& pr, double& out) {
  if (!v.is_number()) {
    pr.add(ptr, v, "must be a number");
    return false;
  }
  out = v.get<double>();
  if (!std::isfinite(out)) {
    pr.add(ptr, v, "must be finite");
    return false;
  }
  return true;
}

/// An integer in [lo, hi) (hi exclusive), with `what` naming the range in the message.
bool get_index(const json& v, const std::string& ptr, Problems& pr, std::int64_t lo,
               std::int64_t hi, const std::string& what, std::int64_t& out) {
  if (!v.is_number_integer()) {
    pr.add(ptr, v, "must be an integer");
    return false;
  }
  if (v.is_number_unsigned() &&
      v.get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    pr.add(ptr, v, what);
    return false;
  }
  out = v.get<std::int64_t>();
  if (out < lo || out >= hi) {
    pr.add(ptr, v, what);
    return false;
  }
  return true;
}

const json* require_array(const json& doc, const char* key, Problems& pr, bool required = true) {
  const auto it = doc.find(key);
  if (it == doc.end()) {
    if (required) pr.add(std::string("/") + key, nullptr, "required key is missing");
    return nullptr;
  }
  if (!it->is_array()) {
    pr.add(std::string("/") + key, *it, "must be an array");
    return nullptr;
  }
  return &*it;
}

struct BoxRead {
  Box box;
  bool ok = false;
};

BoxRead read_box(const json& doc, Problems& pr) {
  BoxRead out;
  const auto it = doc.find("box");
  if (it == doc.end()) {
    pr.add("/box", nullptr, "required key is missing");
    return out;
  }
  if (!it->is_object()) {
    pr.add("/box", *it,
           "must be an object with " + join({std::begin(kBoxKeys), std::end(kBoxKeys)}));
    return out;
  }
  const json& b = *it;
  bool ok = true;
  for (const auto& [k, v] : b.items())
    if (!in(kBoxKeys, k)) {
      pr.add("/box/" + escape_token(k), v,
             "unknown key; expected one of: " + join({std::begin(kBoxKeys), std::end(kBoxKeys)}));
      ok = false;
    }
  double* coords[] = {&out.box.xlo, &out.box.xhi, &out.box.ylo, &out.box.yhi};
  for (int c = 0; c < 4; ++c) {
    const char* k = kBoxKeys[c];
    const auto f = b.find(k);
    if (f == b.end()) {
      pr.add(std::string("/box/") + k, nullptr, "required key is missing");
      ok = false;
    } else if (!get_number(*f, std::string("/box/") + k, pr, *coords[c])) {
      ok = false;
    }
  }
  bool* flags[] = {&out.box.periodic_x, &out.box.periodic_y};
  for (int c = 0; c < 2; ++c) {
    const char* k = kBoxKeys[4 + c];
    const auto f = b.find(k);
    if (f == b.end()) {
      pr.add(std::string("/box/") + k, nullptr, "required key is missing");
      ok = false;
    } else if (!f->is_boolean()) {
      pr.add(std::string("/box/") + k, *f, "must be true or false");
      ok = false;
    } else {
      *flags[c] = f->get<bool>();
    }
  }
  if (ok && !(out.box.xhi > out.box.xlo)) {
    pr.add("/box/xhi", b["xhi"], "must be > /box/xlo = " + format_number(out.box.xlo));
    ok = false;
  }
  if (ok && !(out.box.yhi > out.box.ylo)) {
    pr.add("/box/yhi", b["yhi"], "must be > /box/ylo = " + format_number(out.box.ylo));
    ok = false;
  }
  out.ok = ok;
  return out;
}

/// Reads an image array (bond_ximage / bond_yimage); missing and optional means all 0.
std::vector<std::int8_t> read_images(const json& doc, const char* key, const char* axis,
                                     bool required, bool periodic, bool box_ok, std::size_t n_bonds,
                                     Problems& pr, std::vector<char>& bond_ok) {
  std::vector<std::int8_t> img(n_bonds, 0);
  const json* a = require_array(doc, key, pr, required);
  const std::string base = std::string("/") + key;
  if (!a) {
    if (doc.contains(key) || required) std::fill(bond_ok.begin(), bond_ok.end(), 0);
    return img;
  }
  if (a->size() != n_bonds) {
    pr.add(base, nullptr,
           "has " + std::to_string(a->size()) + " entries, /bonds has " + std::to_string(n_bonds));
    std::fill(bond_ok.begin(), bond_ok.end(), 0);
    return img;
  }
  for (std::size_t k = 0; k < n_bonds; ++k) {
    const json& v = (*a)[k];
    std::int64_t m;
    if (!get_index(v, idx(base, k), pr, -1, 2, "must be -1, 0 or 1", m)) {
      bond_ok[k] = 0;
      continue;
    }
    if (m != 0 && box_ok && !periodic) {
      pr.add(idx(base, k), v, std::string("must be 0: the box is not periodic in ") + axis);
      bond_ok[k] = 0;
      continue;
    }
    img[k] = static_cast<std::int8_t>(m);
  }
  return img;
}

/// Writes `text` to `path` atomically (temporary file in the same folder + rename).
void write_atomically(const std::string& path, const std::string& text) {
  std::string tmpl = path + ".tmp-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw InputError(path + ": cannot write: " + std::strerror(errno));
  const std::string tmp(name.data());
  auto fail = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw InputError(path + ": cannot write: " + std::strerror(err));
  };
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      fail(errno);
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  // mkstemp creates 0600; a sample is an ordinary data file.
  if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) fail(errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw InputError(path + ": cannot write: " + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw InputError(path + ": cannot write: " + std::strerror(err));
  }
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
  return {std::begin(kExtraKeys), std::end(kExtraKeys)};
}

Sample sample_from_json(const json& doc, const std::string& file) {
  Problems pr(file);
  if (!doc.is_object()) {
    pr.add("", doc, "a sample file must be a JSON object");
    pr.raise();
  }
  for (const auto& [k, v] : doc.items())
    if (!in(kStructuralKeys, k) && !in(kExtraKeys, k) && !in(kReadOnlyIgnoredKeys, k))
      pr.add("/" + escape_token(k), v, "unknown key; expected one of: " + join(top_level_keys()));

  const BoxRead br = read_box(doc, pr);
  const Box& box = br.box;
  Sample s;
  s.box = box;

  // Particles.
  const json* parts = require_array(doc, "particles", pr);
  const std::size_t n = parts ? parts->size() : 0;
  std::vector<char> part_ok(n, 1);
  s.x.assign(n, 0.0);
  s.y.assign(n, 0.0);
  s.r.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const json& e = (*parts)[i];
    const std::string ptr = idx("/particles", i);
    if (!e.is_array() || e.size() != 3) {
      pr.add(ptr, e, "must be [x, y, r]");
      part_ok[i] = 0;
      continue;
    }
    double v[3];
    bool ok = true;
    for (int c = 0; c < 3; ++c) ok = get_number(e[c], idx(ptr, c), pr, v[c]) && ok;
    if (!ok) {
      part_ok[i] = 0;
      continue;
    }
    if (!(v[2] > 0)) {
      pr.add(idx(ptr, 2), e[2], "radius must be > 0");
      ok = false;
    }
    if (br.ok) {
      auto check = [&](int c, double lo, double hi, bool periodic, const char* axis) {
        const bool inside = v[c] >= lo && (periodic ? v[c] < hi : v[c] <= hi);
        if (!inside) {
          pr.add(idx(ptr, c), e[c],
                 std::string("centre must lie in the box ") + axis + " range [" + format_number(lo) + ", " +
                     format_number(hi) + (periodic ? ") (periodic: wrapped)" : "]"));
          ok = false;
        }
      };
      check(0, box.xlo, box.xhi, box.periodic_x, "x");
      check(1, box.ylo, box.yhi, box.periodic_y, "y");
    }
    s.x[i] = v[0];
    s.y[i] = v[1];
    s.r[i] = v[2];
    part_ok[i] = ok;
  }

  // Bonds.
  const json* bonds = require_array(doc, "bonds", pr);
  const std::size_t nb = bonds ? bonds->size() : 0;
  std::vector<char> bond_ok(nb, 1);
  s.bonds.assign(nb, Bond{});
  const std::int64_t index_hi =
      parts ? static_cast<std::int64_t>(n) : std::numeric_limits<std::int32_t>::max();
  const std::string range = "particle index out of range [0, " + std::to_string(index_hi) + ")";
  for (std::size_t k = 0; k < nb; ++k) {
    const json& e = (*bonds)[k];
    const std::string ptr = idx("/bonds", k);
    if (!e.is_array() || e.size() != 2) {
      pr.add(ptr, e, "must be [i, j]");
      bond_ok[k] = 0;
      continue;
    }
    std::int64_t ij[2];
    bool ok = true;
    for (int c = 0; c < 2; ++c)
      ok = get_index(e[c], idx(ptr, c), pr, 0, index_hi, range, ij[c]) && ok;
    if (ok && ij[0] == ij[1]) {
      pr.add(ptr, e, "a bond must join two different particles");
      ok = false;
    }
    if (ok) {
      s.bonds[k].i = static_cast<std::int32_t>(ij[0]);
      s.bonds[k].j = static_cast<std::int32_t>(ij[1]);
    }
    bond_ok[k] = ok;
  }
  // Without a particle list no bond can be checked against its particles (already reported).
  if (!parts) std::fill(bond_ok.begin(), bond_ok.end(), 0);
  if (const json* r0 = require_array(doc, "bond_r0", pr)) {
    if (r0->size() != nb) {
      pr.add("/bond_r0", nullptr,
             "has " + std::to_string(r0->size()) + " entries, /bonds has " + std::to_string(nb));
      std::fill(bond_ok.begin(), bond_ok.end(), 0);
    } else {
      for (std::size_t k = 0; k < nb; ++k) {
        double v;
        if (!get_number((*r0)[k], idx("/bond_r0", k), pr, v)) {
          bond_ok[k] = 0;
        } else if (!(v > 0)) {
          pr.add(idx("/bond_r0", k), (*r0)[k], "must be > 0");
          bond_ok[k] = 0;
        } else {
          s.bonds[k].r0 = v;
        }
      }
    }
  } else {
    std::fill(bond_ok.begin(), bond_ok.end(), 0);
  }
  const auto imx =
      read_images(doc, "bond_ximage", "x", false, box.periodic_x, br.ok, nb, pr, bond_ok);
  const auto imy =
      read_images(doc, "bond_yimage", "y", true, box.periodic_y, br.ok, nb, pr, bond_ok);
  for (std::size_t k = 0; k < nb; ++k) {
    s.bonds[k].img_x = imx[k];
    s.bonds[k].img_y = imy[k];
  }

  // Stress free, each pair once.
  std::vector<std::tuple<std::int32_t, std::int32_t, std::size_t>> pairs;
  pairs.reserve(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    if (!bond_ok[k]) continue;
    const Bond& b = s.bonds[k];
    pairs.emplace_back(std::min(b.i, b.j), std::max(b.i, b.j), k);
    if (!br.ok || !part_ok[static_cast<std::size_t>(b.i)] ||
        !part_ok[static_cast<std::size_t>(b.j)])
      continue;
    double dx, dy;
    reference_branch(s, b, dx, dy);
    const double d = std::sqrt(dx * dx + dy * dy);
    if (!(std::abs(d - b.r0) <= kStressFreeRel * b.r0))
      pr.add(idx("/bond_r0", k), (*doc.find("bond_r0"))[k],
             "must equal the reference centre distance " + format_number(d) +
                 " of bond [i, j] with its images (stress free, to 1e-9 relative)");
  }
  std::sort(pairs.begin(), pairs.end());
  for (std::size_t a = 1; a < pairs.size(); ++a) {
    const auto& [i0, j0, k0] = pairs[a - 1];
    const auto& [i1, j1, k1] = pairs[a];
    if (i0 == i1 && j0 == j1)
      pr.add(idx("/bonds", k1), (*bonds)[k1], "same pair as /bonds/" + std::to_string(k0));
  }

  // Fixed particles.
  if (const json* fx = require_array(doc, "fixed", pr)) {
    std::vector<std::pair<std::int64_t, std::size_t>> seen;
    for (std::size_t k = 0; k < fx->size(); ++k) {
      std::int64_t v;
      if (get_index((*fx)[k], idx("/fixed", k), pr, 0, index_hi, range, v)) seen.emplace_back(v, k);
    }
    std::sort(seen.begin(), seen.end());
    for (std::size_t a = 0; a < seen.size(); ++a) {
      if (a > 0 && seen[a].first == seen[a - 1].first) {
        pr.add(idx("/fixed", seen[a].second), (*fx)[seen[a].second],
               "duplicate of /fixed/" + std::to_string(seen[a - 1].second));
        continue;
      }
      s.fixed.push_back(static_cast<std::int32_t>(seen[a].first));
    }
  }

  if (const auto it = doc.find("origin"); it != doc.end()) {
    if (it->is_string())
      s.origin = it->get<std::string>();
    else
      pr.add("/origin", *it, "must be a string");
  } else {
    s.origin = "file " + file;
  }

  if (!pr.empty()) pr.raise();
  normalise_bonds(s);
  // Safety net: the checks above are meant to imply every invariant of check_sample.
  const auto left = check_sample(s);
  if (!left.empty()) {
    for (const auto& l : left) pr.add("", nullptr, l);
    pr.raise();
  }
  return s;
}

Sample read_sample_json(const std::string& path) {
  return sample_from_json(read_json_file(path), path);
}

void write_sample_json(const Sample& s, const std::string& path, const json& extra) {
  {
    std::vector<std::string> problems;
    for (const auto& l : check_sample(s))
      problems.push_back(path + ": cannot write an invalid sample: " + l);
    if (!extra.is_null() && !extra.is_object()) {
      problems.push_back(path + ": extra = " + show(extra) + ": must be a JSON object");
    } else if (extra.is_object()) {
      for (const auto& [k, v] : extra.items())
        if (!in(kExtraKeys, k))
          problems.push_back(
              path + ": extra /" + escape_token(k) + " = " + show(v) +
              ": not a sample file key; expected one of: " + join(sample_json_extra_keys()));
    }
    if (!problems.empty()) throw InputError(problems);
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
      out += "  " + json(k).dump() + ": " + v.dump(-1, ' ', false, json::error_handler_t::replace) +
             ",\n";
    }
  }
  out += "  \"origin\": " + json(s.origin).dump(-1, ' ', false, json::error_handler_t::replace) +
         ",\n";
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
  out += "  \"stats\": " + stats.dump() + "\n}\n";
  write_atomically(path, out);
}

}  // namespace ddem

namespace ddem {

SampleSpec read_sample_spec(const json& js, const std::string& base_dir,
                            std::vector<std::string>& input_files) {
  SampleSpec spec;
  if (js.contains("file")) {
    std::filesystem::path p(js["file"].get<std::string>());
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    const std::string path = p.lexically_normal().string();
    GivenSample g;
    g.sample = std::make_shared<const Sample>(read_sample_json(path));  // names its own file
    g.source = path;
    g.sha256 = file_fingerprint(path)["sha256"];
    input_files.push_back(path);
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
    rp.bond_tolerance = r["bond_tolerance_rmin"].get<double>() * rp.rmin;
    spec.source = rp;
  }
  if (js.contains("tile")) {
    spec.tile_x = js["tile"][0];
    spec.tile_y = js["tile"][1];
  }
  return spec;
}

Sample build_sample(const SampleSpec& spec, const std::string& file, const std::string& pointer) {
  try {
    return make_sample(spec);
  } catch (const InputError& e) {
    if (std::holds_alternative<GivenSample>(spec.source) && spec.tile_x == 1 && spec.tile_y == 1)
      throw;
    std::vector<std::string> lines;
    for (const auto& p : e.problems()) lines.push_back(file + ": " + pointer + "/" + p);
    throw InputError(lines);
  }
}

}  // namespace ddem
