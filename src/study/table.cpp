#include "study/table.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/format.hpp"

namespace ddem {
namespace {

bool same_coords(const std::vector<Coordinate>& a, const std::vector<Coordinate>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].axis != b[k].axis || a[k].value != b[k].value) return false;
  return true;
}

std::vector<Coordinate> without_realisation(const std::vector<Coordinate>& c) {
  std::vector<Coordinate> out;
  for (const auto& x : c)
    if (x.axis != "realisation") out.push_back(x);
  return out;
}

}  // namespace

int Table::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k].name == name) return static_cast<int>(k);
  return -1;
}

std::size_t Table::failed_points() const {
  std::size_t n = 0;
  for (const auto& p : points) n += p.ok ? 0 : 1;
  return n;
}

std::vector<std::pair<std::string, std::string>> study_family(const StudySpec& spec) {
  std::vector<std::pair<std::string, std::string>> f;
  const SampleTemplate& t = spec.sample;
  f.emplace_back("experiment", std::string(to_string(spec.experiment)));
  switch (t.kind) {
    case SampleTemplate::Kind::fixed:
      f.emplace_back("sample", canonical(t.fixed));
      break;
    case SampleTemplate::Kind::random_cell:
    case SampleTemplate::Kind::random_strip:
      f.emplace_back("generator", t.kind == SampleTemplate::Kind::random_cell
                                      ? "random packing, cell periodic in x and y (FIRE)"
                                      : "random packing, strip walled in x, periodic in y (FIRE)");
      f.emplace_back("radii", "uniform in [rmin, rmax]");
      f.emplace_back("rmin", format_number(t.rmin));
      f.emplace_back("rmax", format_number(t.rmax));
      f.emplace_back("size_ratio", format_number(t.rmax / t.rmin));
      f.emplace_back("bond_tolerance_rmin", format_number(t.bond_tolerance_rmin));
      f.emplace_back("n_particles", std::to_string(t.n_particles));
      if (t.kind == SampleTemplate::Kind::random_strip) {
        f.emplace_back("length", format_number(t.length));
        f.emplace_back("height", format_number(t.height));
      }
      f.emplace_back("tile", std::to_string(t.tile_x) + "x" + std::to_string(t.tile_y));
      break;
  }
  f.emplace_back("kn", format_number(spec.kn));
  f.emplace_back("rho_p", format_number(spec.rho_p));
  f.emplace_back("thickness", format_number(spec.base.thickness));
  f.emplace_back("kinematics", std::string(to_string(spec.base.kinematics)));
  f.emplace_back("plane", std::string(to_string(spec.micro.plane)));
  f.emplace_back("particle_area", std::string(to_string(spec.micro.particle_area)));
  return f;
}

Table make_table(const StudySpec& spec, const std::vector<Point>& points,
                 const std::vector<PointRow>& outcomes) {
  if (outcomes.size() != points.size())
    throw std::logic_error("make_table: one outcome per point expected");
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Table t;
  t.experiment = spec.experiment;
  t.columns = experiment_columns(spec.experiment);
  t.family = study_family(spec);
  t.realisations = spec.realisations;
  for (const auto& name : axis_names())
    if (name != "realisation" && !points.empty())
      for (const auto& c : points.front().coords)
        if (c.axis == name) t.axes.push_back(name);
  t.points = outcomes;
  const std::size_t nc = t.columns.size();
  for (std::size_t k = 0; k < points.size();) {
    AggregateRow row;
    row.coords = without_realisation(points[k].coords);
    std::size_t end = k;
    while (end < points.size() && same_coords(without_realisation(points[end].coords), row.coords))
      ++end;
    row.mean.assign(nc, kNaN);
    row.sd.assign(nc, kNaN);
    row.se.assign(nc, kNaN);
    for (std::size_t q = k; q < end; ++q) {
      const PointRow& p = outcomes[q];
      row.seconds += p.seconds;
      if (p.ok)
        ++row.n_ok;
      else {
        ++row.n_failed;
        row.failures.push_back(p.reason);
      }
    }
    for (std::size_t c = 0; c < nc; ++c) {
      double sum = 0;
      std::size_t n = 0;
      for (std::size_t q = k; q < end; ++q)
        if (outcomes[q].ok && !std::isnan(outcomes[q].values[c])) {
          sum += outcomes[q].values[c];
          ++n;
        }
      if (n == 0) continue;
      const double mean = sum / static_cast<double>(n);
      row.mean[c] = mean;
      if (n < 2) continue;
      double ss = 0;
      for (std::size_t q = k; q < end; ++q)
        if (outcomes[q].ok && !std::isnan(outcomes[q].values[c]))
          ss += (outcomes[q].values[c] - mean) * (outcomes[q].values[c] - mean);
      row.sd[c] = std::sqrt(ss / static_cast<double>(n - 1));
      row.se[c] = row.sd[c] / std::sqrt(static_cast<double>(n));
    }
    t.rows.push_back(std::move(row));
    k = end;
  }
  return t;
}

}  // namespace ddem
