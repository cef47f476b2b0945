#include "sample/sample.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <tuple>

namespace ddem {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

double total_disc_area(const std::vector<double>& r) {
  double sum = 0, comp = 0;
  for (double v : r) {
    const double a = kPi * v * v;
    const double t = sum + a;
    comp += std::abs(sum) >= std::abs(a) ? (sum - t) + a : (a - t) + sum;
    sum = t;
  }
  return sum + comp;
}

SampleStats compute_stats(const Sample& s) {
  SampleStats st;
  st.n_particles = s.size();
  st.n_bonds = s.bonds.size();
  const double disc_area = total_disc_area(s.r);
  const double box_area = s.box.area();
  st.solid_fraction = box_area > 0 ? disc_area / box_area : 0;
  st.porosity = 1 - st.solid_fraction;
  st.mean_coordination = st.n_particles > 0 ? 2.0 * static_cast<double>(st.n_bonds) /
                                                  static_cast<double>(st.n_particles)
                                            : 0;

  std::vector<int> count(s.size(), 0);
  double sum_rel = 0;
  std::size_t n_overlap = 0;
  for (const Bond& b : s.bonds) {
    if (b.i < 0 || b.j < 0 || static_cast<std::size_t>(b.i) >= s.size() ||
        static_cast<std::size_t>(b.j) >= s.size())
      continue;  // invalid bonds are check_sample's business; stats skip them
    ++count[b.i];
    ++count[b.j];
    const double h0 = s.r[b.i] + s.r[b.j] - b.r0;
    if (h0 > 0) {
      const double rel = h0 / std::min(s.r[b.i], s.r[b.j]);
      sum_rel += rel;
      ++n_overlap;
      st.max_overlap_rel = std::max(st.max_overlap_rel, rel);
    }
  }
  st.mean_overlap_rel = n_overlap > 0 ? sum_rel / static_cast<double>(n_overlap) : 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (count[i] < 2) st.under_two_bonds.push_back(static_cast<std::int32_t>(i));
  return st;
}

std::vector<Problem> check_sample(const Sample& s) {
  std::vector<Problem> out;
  const Box& b = s.box;
  if (!(std::isfinite(b.xlo) && std::isfinite(b.xhi) && b.xhi > b.xlo))
    out.push_back({"box", "x in [" + fmt(b.xlo) + ", " + fmt(b.xhi) + "]", "must be finite with xhi > xlo"});
  if (!(std::isfinite(b.ylo) && std::isfinite(b.yhi) && b.yhi > b.ylo))
    out.push_back({"box", "y in [" + fmt(b.ylo) + ", " + fmt(b.yhi) + "]", "must be finite with yhi > ylo"});
  if (s.x.size() != s.r.size() || s.y.size() != s.r.size()) {
    out.push_back({"particles", "",
                   "x, y, r have different lengths (" + std::to_string(s.x.size()) + ", " +
                       std::to_string(s.y.size()) + ", " + std::to_string(s.r.size()) + ")"});
    return out;  // nothing below can be indexed safely
  }
  const std::size_t n = s.size();
  const std::string range = "[0, " + std::to_string(n) + ")";
  auto at = [](const char* list, std::size_t k) { return std::string(list) + "/" + std::to_string(k); };

  // Centres: in [lo, hi) on a periodic axis (wrapped), in [lo, hi] on a walled one.
  auto check_coord = [&](std::size_t i, const char* name, double v, double lo, double hi,
                         bool periodic) {
    const bool ok = std::isfinite(v) && v >= lo && (periodic ? v < hi : v <= hi);
    if (!ok)
      out.push_back({at("particles", i), std::string(name) + " = " + fmt(v),
                     "must lie in [" + fmt(lo) + ", " + fmt(hi) + (periodic ? ")" : "]") +
                         (periodic ? " (periodic axis, wrapped)" : "")});
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(s.r[i]) && s.r[i] > 0))
      out.push_back({at("particles", i), "r = " + fmt(s.r[i]), "must be > 0"});
    check_coord(i, "x", s.x[i], b.xlo, b.xhi, b.periodic_x);
    check_coord(i, "y", s.y[i], b.ylo, b.yhi, b.periodic_y);
  }

  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    const Bond& bd = s.bonds[k];
    const std::string where = at("bonds", k);
    const std::string pair = "(" + std::to_string(bd.i) + ", " + std::to_string(bd.j) + ")";
    const bool i_ok = bd.i >= 0 && static_cast<std::size_t>(bd.i) < n;
    const bool j_ok = bd.j >= 0 && static_cast<std::size_t>(bd.j) < n;
    if (!i_ok) out.push_back({where, pair, "i out of range " + range});
    if (!j_ok) out.push_back({where, pair, "j out of range " + range});
    if (bd.i >= bd.j) out.push_back({where, pair, "must have i < j"});
    bool img_ok = true;
    const std::string images = "images (" + std::to_string(bd.img_x) + ", " + std::to_string(bd.img_y) + ")";
    if (bd.img_x < -1 || bd.img_x > 1 || bd.img_y < -1 || bd.img_y > 1) {
      out.push_back({where, images, "must be in {-1, 0, 1}"});
      img_ok = false;
    }
    if (bd.img_x != 0 && !b.periodic_x) {
      out.push_back({where, images, "img_x must be 0: the box is not periodic in x"});
      img_ok = false;
    }
    if (bd.img_y != 0 && !b.periodic_y) {
      out.push_back({where, images, "img_y must be 0: the box is not periodic in y"});
      img_ok = false;
    }
    if (!(std::isfinite(bd.r0) && bd.r0 > 0)) {
      out.push_back({where, "r0 = " + fmt(bd.r0), "must be > 0"});
    } else if (i_ok && j_ok && img_ok && bd.i != bd.j) {
      double dx, dy;
      reference_branch(s, bd, dx, dy);
      const double d = std::sqrt(dx * dx + dy * dy);
      if (!(std::abs(d - bd.r0) <= kStressFreeRel * bd.r0))
        out.push_back({where, "r0 = " + fmt(bd.r0),
                       "differs from the reference centre distance " + fmt(d) +
                           " (must be stress free to 1e-9 relative)"});
    }
    if (k > 0) {
      const Bond& p = s.bonds[k - 1];
      if (std::tie(p.i, p.j) >= std::tie(bd.i, bd.j))
        out.push_back({where, pair,
                       "bonds must be sorted by (i, j) with each pair once; previous is (" +
                           std::to_string(p.i) + ", " + std::to_string(p.j) + ")"});
    }
  }

  for (std::size_t k = 0; k < s.fixed.size(); ++k) {
    const std::int32_t f = s.fixed[k];
    if (f < 0 || static_cast<std::size_t>(f) >= n)
      out.push_back({at("fixed", k), std::to_string(f), "particle out of range " + range});
    if (k > 0 && s.fixed[k - 1] >= f)
      out.push_back({at("fixed", k), std::to_string(f),
                     "list must be sorted and unique (" + std::to_string(s.fixed[k - 1]) + " before)"});
  }
  return out;
}

std::vector<std::size_t> band_order(const Box& box, double band, const std::vector<double>& x,
                                    const std::vector<double>& y) {
  const bool along_x = box.lx() >= box.ly();
  const std::vector<double>& cl = along_x ? x : y;  // along the bands' sequence
  const std::vector<double>& cs = along_x ? y : x;  // along one band
  const double lo = along_x ? box.xlo : box.ylo;
  const double len = along_x ? box.lx() : box.ly();
  const long nb = std::max(1L, static_cast<long>(std::floor(len / band)));
  const double w = len / static_cast<double>(nb);
  const std::size_t n = x.size();
  std::vector<long> key(n);
  for (std::size_t i = 0; i < n; ++i)
    key[i] = std::clamp(static_cast<long>(std::floor((cl[i] - lo) / w)), 0L, nb - 1);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (key[a] != key[b]) return key[a] < key[b];
    if (cs[a] != cs[b]) return (key[a] % 2 == 0) ? cs[a] < cs[b] : cs[a] > cs[b];
    return a < b;
  });
  return order;
}

void permute(std::vector<double>& v, const std::vector<std::size_t>& order) {
  std::vector<double> t(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) t[k] = v[order[k]];
  v.swap(t);
}

void renumber(Sample& s, const std::vector<std::size_t>& order) {
  const std::size_t n = order.size();
  std::vector<std::int32_t> index(n);  // old particle -> new
  for (std::size_t k = 0; k < n; ++k) index[order[k]] = static_cast<std::int32_t>(k);
  permute(s.x, order);
  permute(s.y, order);
  permute(s.r, order);
  for (Bond& b : s.bonds) {
    b.i = index[static_cast<std::size_t>(b.i)];
    b.j = index[static_cast<std::size_t>(b.j)];
  }
  normalise_bonds(s);
  for (std::int32_t& f : s.fixed) f = index[static_cast<std::size_t>(f)];
  std::sort(s.fixed.begin(), s.fixed.end());
}

void normalise_bonds(Sample& s) {
  for (Bond& b : s.bonds) {
    if (b.i > b.j) {
      std::swap(b.i, b.j);
      b.img_x = static_cast<std::int8_t>(-b.img_x);
      b.img_y = static_cast<std::int8_t>(-b.img_y);
    }
  }
  // A total order (images and r0 break ties) so the result never depends on the input order.
  std::sort(s.bonds.begin(), s.bonds.end(), [](const Bond& a, const Bond& b) {
    return std::tie(a.i, a.j, a.img_x, a.img_y, a.r0) < std::tie(b.i, b.j, b.img_x, b.img_y, b.r0);
  });
}

}  // namespace ddem
