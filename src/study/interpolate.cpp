#include "study/interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/format.hpp"

namespace ddem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int sign(double v) { return (v > 0) - (v < 0); }

// Shape-preserving three-point end slope (Fritsch-Carlson's end condition as in Moler's pchip).
double end_slope(double h0, double h1, double d0, double d1) {
  double s = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (sign(s) != sign(d0))
    s = 0;
  else if (sign(d0) != sign(d1) && std::abs(s) > std::abs(3 * d0))
    s = 3 * d0;
  return s;
}

// PCHIP slope at node k of (x, y), n >= 3.
double slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t k) {
  const std::size_t n = x.size();
  auto secant = [&](std::size_t i) { return (y[i + 1] - y[i]) / (x[i + 1] - x[i]); };
  if (k == 0) return end_slope(x[1] - x[0], x[2] - x[1], secant(0), secant(1));
  if (k == n - 1)
    return end_slope(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], secant(n - 2), secant(n - 3));
  const double hl = x[k] - x[k - 1], hr = x[k + 1] - x[k];
  const double dl = secant(k - 1), dr = secant(k);
  if (sign(dl) * sign(dr) <= 0) return 0;  // a local extremum (or flat): zero slope
  const double w1 = 2 * hr + hl, w2 = hr + 2 * hl;
  return (w1 + w2) / (w1 / dl + w2 / dr);  // weighted harmonic mean (Fritsch-Butland)
}

}  // namespace

double pchip(const std::vector<double>& x, const std::vector<double>& y, double t) {
  const std::size_t n = x.size();
  std::size_t k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin());
  k = std::clamp<std::size_t>(k == 0 ? 0 : k - 1, 0, n - 2);
  const double h = x[k + 1] - x[k];
  const double s = (t - x[k]) / h;
  if (n == 2) return y[0] + s * (y[1] - y[0]);
  const double d0 = slope(x, y, k), d1 = slope(x, y, k + 1);
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  return h00 * y[k] + h10 * h * d0 + h01 * y[k + 1] + h11 * h * d1;
}

GridInterpolator::GridInterpolator(const Table& table) : table_(table) {
  std::vector<Problem> problems;
  if (table.rows.empty()) throw InputError(Problem{"rows", "", "the table has no rows: nothing to interpolate"});
  // Distinct values of every varied axis.
  std::map<std::string, std::vector<double>> values;
  for (const auto& row : table.rows)
    for (const auto& c : row.coords) {
      if (!std::holds_alternative<double>(c.value)) {
        problems.push_back({"axes/" + c.axis, "", "has string values; interpolate a table with one value of it"});
        continue;
      }
      values[c.axis].push_back(std::get<double>(c.value));
    }
  for (const auto& name : table.axes) {
    auto v = values[name];
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    if (v.empty()) {
      problems.push_back({"axes/" + name, "", "no row has a value of this axis"});
      continue;
    }
    if (v.size() == 1) {
      fixed_.emplace_back(name, v.front());
      continue;
    }
    GridAxis a{name, v, axis_scale(name)};
    if (a.scale == AxisScale::log10 && v.front() <= 0)
      problems.push_back({"axes/" + name, format_number(v.front()), "must be > 0 to be interpolated in log10"});
    if (a.scale == AxisScale::sqrt && v.front() < 0)
      problems.push_back({"axes/" + name, format_number(v.front()), "must be >= 0 to be interpolated in sqrt"});
    axes_.push_back(a);
  }
  throw_if_any(problems);
  std::size_t total = 1;
  stride_.assign(axes_.size(), 0);
  for (std::size_t a = axes_.size(); a-- > 0;) {
    stride_[a] = total;
    total *= axes_[a].nodes.size();
  }
  row_of_.assign(total, table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    std::size_t flat = 0, placed = 0;
    for (const auto& c : table.rows[r].coords) {
      const int a = axis(c.axis);
      if (a < 0) continue;
      ++placed;
      const auto& nodes = axes_[static_cast<std::size_t>(a)].nodes;
      const auto k = static_cast<std::size_t>(
          std::lower_bound(nodes.begin(), nodes.end(), std::get<double>(c.value)) - nodes.begin());
      flat += k * stride_[static_cast<std::size_t>(a)];
    }
    if (placed != axes_.size())
      throw InputError(Problem{"rows/" + std::to_string(r), "", "has " + std::to_string(placed) + " of the grid's " + std::to_string(axes_.size()) + " axis values: not a grid table"});
    if (row_of_[flat] != table.rows.size())
      throw InputError(Problem{"rows/" + std::to_string(r), "", "sits at the grid point of row " + std::to_string(row_of_[flat]) + ": not a grid table"});
    row_of_[flat] = r;
  }
  const auto missing = std::count(row_of_.begin(), row_of_.end(), table.rows.size());
  if (missing > 0)
    throw InputError(Problem{"rows", "", std::to_string(missing) + " of the " + std::to_string(total) +
                                   " grid points have no row (a Latin-hypercube or partial table cannot be "
                                   "interpolated on a grid)"});

  const std::size_t nc = table.columns.size();
  line_.assign(nc, {});
  inputs_.assign(nc, {-1, -1});
  for (std::size_t c = 0; c < nc; ++c) {
    for (const GridAxis& a : axes_) line_[c].push_back(line_scale(table.columns[c].quantity, a.name));
    const Derivation& d = table.columns[c].derived;
    if (d.f != nullptr && table.column(d.a) >= 0 && table.column(d.b) >= 0)
      inputs_[c] = {table.column(d.a), table.column(d.b)};
  }
  // Leave-one-out along every axis with >= 3 nodes, at nodes interior to it: column c's
  // prediction at node flat from its grid line along a without it (NaN if the line has a gap).
  auto predict = [&](std::size_t c, std::size_t a, std::size_t flat) {
    const std::size_t n = axes_[a].nodes.size();
    const std::size_t i = (flat / stride_[a]) % n;
    std::vector<double> xs, ys;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double y = table.rows[row_of_[flat + (j - i) * stride_[a]]].mean[c];
      if (std::isnan(y)) return kNaN;
      xs.push_back(axes_[a].nodes[j]);
      ys.push_back(y);
    }
    return line(c, a, xs, std::move(ys), axes_[a].nodes[i]);
  };
  loo_.assign(nc, std::vector<std::vector<double>>(axes_.size(), std::vector<double>(total, kNaN)));
  for (std::size_t c = 0; c < nc; ++c)
    for (std::size_t flat = 0; flat < total; ++flat) {
      const double own = table.rows[row_of_[flat]].mean[c];
      if (std::isnan(own)) continue;
      for (std::size_t a = 0; a < axes_.size(); ++a) {
        const std::size_t n = axes_[a].nodes.size();
        const std::size_t i = (flat / stride_[a]) % n;
        if (n < 3 || i == 0 || i == n - 1) continue;
        const auto [ia, ib] = inputs_[c];
        const double v = ia < 0 ? predict(c, a, flat)
                                : table.columns[c].derived.f(predict(static_cast<std::size_t>(ia), a, flat),
                                                             predict(static_cast<std::size_t>(ib), a, flat));
        if (!std::isnan(v)) loo_[c][a][flat] = std::abs(v - own);
      }
    }
}

int GridInterpolator::axis(const std::string& name) const {
  for (std::size_t a = 0; a < axes_.size(); ++a)
    if (axes_[a].name == name) return static_cast<int>(a);
  return -1;
}

AxisScale axis_scale(const std::string& name) {
  if (name == "kn_over_ep") return AxisScale::log10;
  if (name == "kt_over_kn") return AxisScale::sqrt;
  return AxisScale::linear;
}

LineScale line_scale(Quantity q, const std::string& axis) {
  LineScale s{axis_scale(axis), ValueScale::value};
  if ((axis == "kn_over_ep" || axis == "nu_p") && q != Quantity::other) {
    s.coordinate = AxisScale::linear;
    s.value = q == Quantity::modulus ? ValueScale::reciprocal : ValueScale::reciprocal_square;
  }
  return s;
}

namespace {
double to_coordinate(AxisScale s, double x) {
  switch (s) {
    case AxisScale::log10: return std::log10(x);
    case AxisScale::sqrt: return std::sqrt(x);
    case AxisScale::linear: break;
  }
  return x;
}
double to_value(ValueScale s, double y) {
  switch (s) {
    case ValueScale::reciprocal: return 1 / y;
    case ValueScale::reciprocal_square: return 1 / (y * y);
    case ValueScale::value: break;
  }
  return y;
}
double from_value(ValueScale s, double v) {
  switch (s) {
    case ValueScale::reciprocal: return 1 / v;
    case ValueScale::reciprocal_square: return 1 / std::sqrt(v);
    case ValueScale::value: break;
  }
  return v;
}
}  // namespace

double GridInterpolator::coordinate(std::size_t a, double x) const {
  return to_coordinate(axes_[a].scale, x);
}

double GridInterpolator::line(std::size_t c, std::size_t a, const std::vector<double>& xs,
                              std::vector<double> ys, double x) const {
  const LineScale& s = line_[c][a];
  std::vector<double> cs;
  for (const double v : xs) cs.push_back(to_coordinate(s.coordinate, v));
  const double at = to_coordinate(s.coordinate, x);
  const bool positive = std::all_of(ys.begin(), ys.end(), [](double y) { return y > 0 && std::isfinite(y); });
  if (s.value != ValueScale::value && positive) {
    for (double& y : ys) y = to_value(s.value, y);
    const double v = pchip(cs, ys, at);
    if (v > 0) return from_value(s.value, v);  // PCHIP stays within the data's range: always
    for (double& y : ys) y = from_value(s.value, y);
  }
  if (s.coordinate == axes_[a].scale) return pchip(cs, ys, at);
  // Values that cannot be transformed: as a column of no quantity (the axis' own coordinate).
  cs.clear();
  for (const double v : xs) cs.push_back(coordinate(a, v));
  return pchip(cs, ys, coordinate(a, x));
}

bool GridInterpolator::inside(const std::vector<double>& x, Problem* why) const {
  if (x.size() != axes_.size()) throw std::logic_error("GridInterpolator: one value per axis");
  for (std::size_t a = 0; a < axes_.size(); ++a) {
    const auto& nodes = axes_[a].nodes;
    if (!(x[a] >= nodes.front() && x[a] <= nodes.back())) {
      if (why)
        *why = {axes_[a].name, format_number(x[a]),
                "outside the table, which covers [" + format_number(nodes.front()) + ", " +
                    format_number(nodes.back()) + "]; nothing is extrapolated"};
      return false;
    }
  }
  return true;
}

void GridInterpolator::locate(const std::vector<double>& x, std::vector<std::size_t>& cell) const {
  cell.resize(axes_.size());
  for (std::size_t a = 0; a < axes_.size(); ++a) {
    const auto& nodes = axes_[a].nodes;
    auto k = static_cast<std::size_t>(std::upper_bound(nodes.begin(), nodes.end(), x[a]) -
                                      nodes.begin());
    cell[a] = std::clamp<std::size_t>(k == 0 ? 0 : k - 1, 0, nodes.size() - 2);
  }
}

double GridInterpolator::eval(int column, const std::vector<double>& x,
                              const std::vector<std::size_t>& cell, std::size_t a,
                              std::size_t base) const {
  if (a == axes_.size()) return table_.rows[row_of_[base]].mean[static_cast<std::size_t>(column)];
  const std::size_t n = axes_[a].nodes.size();
  const std::size_t lo = cell[a] == 0 ? 0 : cell[a] - 1, hi = std::min(n - 1, cell[a] + 2);
  std::vector<double> xs, ys;
  for (std::size_t j = lo; j <= hi; ++j) {
    xs.push_back(axes_[a].nodes[j]);
    ys.push_back(eval(column, x, cell, a + 1, base + j * stride_[a]));
  }
  // The window [k-1, k+2] gives the slopes at k and k+1 that the whole line gives (the end
  // slopes use the first or last three nodes, which the window holds).
  return line(static_cast<std::size_t>(column), a, xs, std::move(ys), x[a]);
}

double GridInterpolator::mean(int column, const std::vector<double>& x,
                              const std::vector<std::size_t>& cell) const {
  const auto [a, b] = inputs_[static_cast<std::size_t>(column)];
  if (a < 0) return eval(column, x, cell, 0, 0);
  return table_.columns[static_cast<std::size_t>(column)].derived.f(eval(a, x, cell, 0, 0),
                                                                     eval(b, x, cell, 0, 0));
}

double GridInterpolator::value(int column, const std::vector<double>& x) const {
  if (!inside(x)) return kNaN;
  std::vector<std::size_t> cell;
  locate(x, cell);
  return mean(column, x, cell);
}

Interpolated GridInterpolator::at(int column, const std::vector<double>& x) const {
  if (column < 0 || static_cast<std::size_t>(column) >= table_.columns.size())
    throw std::logic_error("GridInterpolator: no such column");
  Problem why;
  if (!inside(x, &why)) throw InputError(why);
  std::vector<std::size_t> cell;
  locate(x, cell);
  Interpolated out;
  out.value = mean(column, x, cell);
  // The cell's corners: LOO errors, and multilinear weights for the scatter.
  const std::size_t d = axes_.size();
  for (std::size_t corner = 0; corner < (std::size_t{1} << d); ++corner) {
    std::size_t flat = 0;
    double w = 1;
    for (std::size_t a = 0; a < d; ++a) {
      const bool up = (corner >> a) & 1;
      const std::size_t k = cell[a] + (up ? 1 : 0);
      const double x0 = coordinate(a, axes_[a].nodes[cell[a]]);
      const double x1 = coordinate(a, axes_[a].nodes[cell[a] + 1]);
      const double s = (coordinate(a, x[a]) - x0) / (x1 - x0);
      w *= up ? s : 1 - s;
      flat += k * stride_[a];
    }
    const AggregateRow& row = table_.rows[row_of_[flat]];
    const auto c = static_cast<std::size_t>(column);
    if (std::isnan(row.mean[c])) {
      std::string at;
      for (const auto& co : row.coords)
        at += (at.empty() ? "" : ", ") + co.axis + " = " +
              (std::holds_alternative<double>(co.value) ? format_number(std::get<double>(co.value))
                                                        : std::get<std::string>(co.value));
      throw InputError(Problem{"", "", "no value of " + table_.columns[c].name + " at the grid point (" + at + ")" +
                                   (row.failures.empty() ? "" : ": " + row.failures.front())});
    }
    for (std::size_t a = 0; a < d; ++a)
      if (loo_[c][a][flat] > out.loo_error) {  // false for NaN
        out.loo_error = loo_[c][a][flat];
        out.loo_axis = axes_[a].name;
      }
    if (w > 0) {
      if (!std::isnan(row.sd[c])) out.sd += w * row.sd[c];
      if (!std::isnan(row.se[c])) out.se += w * row.se[c];
    }
  }
  return out;
}

LooStats GridInterpolator::leave_one_out(int column) const {
  LooStats s;
  const auto c = static_cast<std::size_t>(column);
  std::vector<double> sds, ses;
  for (std::size_t flat = 0; flat < row_of_.size(); ++flat) {
    const AggregateRow& row = table_.rows[row_of_[flat]];
    if (!std::isnan(row.sd[c])) sds.push_back(row.sd[c]);
    if (!std::isnan(row.se[c])) ses.push_back(row.se[c]);
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return kNaN;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  // The errors of the nodes along axis `only` (all axes: each node's largest).
  auto errors = [&](std::size_t only) {
    LooErrors out;
    double sum_abs = 0, sum_rel = 0;
    std::vector<double> over_sd;
    for (std::size_t flat = 0; flat < row_of_.size(); ++flat) {
      double e = kNaN;
      for (std::size_t a = 0; a < axes_.size(); ++a)
        if ((only == axes_.size() || a == only) && !std::isnan(loo_[c][a][flat]))
          e = std::isnan(e) ? loo_[c][a][flat] : std::max(e, loo_[c][a][flat]);
      if (std::isnan(e)) continue;
      ++out.nodes;
      out.max_abs = std::max(out.max_abs, e);
      sum_abs += e * e;
      const double mean = table_.rows[row_of_[flat]].mean[c];
      const double rel = mean != 0 ? e / std::abs(mean) : 0;
      out.max_rel = std::max(out.max_rel, rel);
      sum_rel += rel * rel;
      const double sd = table_.rows[row_of_[flat]].sd[c];
      if (sd > 0) over_sd.push_back(e / sd);  // false for NaN
    }
    if (out.nodes) {
      out.rms_abs = std::sqrt(sum_abs / static_cast<double>(out.nodes));
      out.rms_rel = std::sqrt(sum_rel / static_cast<double>(out.nodes));
    }
    out.median_over_sd = median(over_sd);
    const auto above = std::count_if(over_sd.begin(), over_sd.end(), [](double r) { return r > 1; });
    out.share_above_sd =
        over_sd.empty() ? kNaN : static_cast<double>(above) / static_cast<double>(over_sd.size());
    return out;
  };
  static_cast<LooErrors&>(s) = errors(axes_.size());
  for (std::size_t a = 0; a < axes_.size(); ++a)
    if (axes_[a].nodes.size() >= 3) s.by_axis.emplace_back(axes_[a].name, errors(a));
  s.median_sd = median(sds);
  s.median_se = median(ses);
  auto rms = [](const std::vector<double>& v) {
    double sum = 0;
    for (const double x : v) sum += x * x;
    return v.empty() ? kNaN : std::sqrt(sum / static_cast<double>(v.size()));
  };
  s.rms_sd = rms(sds);
  s.rms_se = rms(ses);
  return s;
}

std::vector<GridInterpolator::LooNode> GridInterpolator::worst_nodes(int column,
                                                                     std::size_t count) const {
  const auto c = static_cast<std::size_t>(column);
  std::vector<LooNode> nodes;
  for (std::size_t flat = 0; flat < row_of_.size(); ++flat)
    for (std::size_t a = 0; a < axes_.size(); ++a)
      if (!std::isnan(loo_[c][a][flat]))
        nodes.push_back({row_of_[flat], axes_[a].name, loo_[c][a][flat], table_.rows[row_of_[flat]].sd[c]});
  auto ratio = [](const LooNode& n) { return n.sd > 0 ? n.error / n.sd : -1.0; };  // false for NaN
  auto before = [&](const LooNode& x, const LooNode& y) {
    return ratio(x) != ratio(y) ? ratio(x) > ratio(y) : x.error > y.error;
  };
  const std::size_t keep = std::min(count, nodes.size());
  std::partial_sort(nodes.begin(), nodes.begin() + static_cast<long>(keep), nodes.end(), before);
  nodes.resize(keep);
  return nodes;
}

}  // namespace ddem
