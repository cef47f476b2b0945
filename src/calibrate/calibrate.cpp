#include "calibrate/calibrate.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"
#include "core/format.hpp"

namespace ddem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// A known Ep is an equality: reached when log(Ep / Ep_known) is within this (1e-6 relative).
constexpr double kEpTolerance = 1e-6;
/// Penalty scale of the Ep constraints in the global stage (which takes no constraints): a
/// violation of 1e-3 in log Ep costs as much as one tolerance of a target.
constexpr double kEpPenaltyScale = 1e-3;

double to_coord(AxisScale s, double x) {
  switch (s) {
    case AxisScale::log10: return std::log10(x);
    case AxisScale::sqrt: return std::sqrt(x);
    case AxisScale::linear: break;
  }
  return x;
}
double from_coord(AxisScale s, double c) {
  switch (s) {
    case AxisScale::log10: return std::pow(10.0, c);
    case AxisScale::sqrt: return c * c;
    case AxisScale::linear: break;
  }
  return c;
}

// Which table columns a target uses, in order E, nu, c_l, c_s (-1: not used).
enum Col { kE = 0, kNu = 1, kCl = 2, kCs = 3 };

struct FreeAxis {
  int axis = 0;  // index into the interpolator's axes
  std::string name;
  AxisScale scale = AxisScale::linear;
  double lo = 0, hi = 0;  // in the interpolation coordinate
};

struct Eval {
  double misfit = kInf, max_residual = kInf;
  double kn = 0, ep = 0;
  double h_eq = 0;        // log(Ep / Ep_known)
  double g_lo = 0, g_hi = 0;  // log(Ep_min / Ep), log(Ep / Ep_max) (<= 0 satisfied)
  double phi[4] = {0, 0, 0, 0};
};

// The wave speeds over sqrt(kn / rho) of the isotropic projection, exact functions of its E and
// nu in the plane-strain reading:
//   c_l^2 rho / kn = Phi_E (1 - Phi_nu) / ((1 + Phi_nu)(1 - 2 Phi_nu)),
//   c_s^2 rho / kn = Phi_E / (2 (1 + Phi_nu)).
// They are derived from the interpolated Phi_E, Phi_nu rather than interpolated on their own:
// the held-out check of the DDEM table (results/tables/) finds c_l's own interpolation off by up
// to 4 % where nu_p -> 0.5 and the particles are soft, Phi_E and Phi_nu by < 0.3 %.
double speed_over_sqrt_kn_rho(bool longitudinal, double phi_E, double phi_nu) {
  return longitudinal ? std::sqrt(phi_E * (1 - phi_nu) / ((1 + phi_nu) * (1 - 2 * phi_nu)))
                      : std::sqrt(phi_E / (2 * (1 + phi_nu)));
}

// A shape quantity (independent of kn): for residual roots and reachable ranges.
struct Shape {
  std::string name;
  double target = 0;
};

// The inverse problem on one model table at the target's porosity.
class Inversion {
 public:
  Inversion(const CalibrationTarget& t, const GridInterpolator& g, Model model, std::string source)
      : t_(t), g_(g), model_(model), source_(std::move(source)) {
    const std::string plane(to_string(t.plane));
    const std::string names[4] = {"phi_E_" + plane, "phi_nu_" + plane, "c_l_over_sqrt_kn_rho",
                                  "c_s_over_sqrt_kn_rho"};
    for (int c = 0; c < 4; ++c) {
      cols_[c] = g.table().column(names[c]);
      if (cols_[c] < 0)
        throw InputError(file_problem(source_, "not a table of elastic constants (no column " + names[c] + ")"));
    }
    strain_E_ = g.table().column("phi_E_plane_strain");
    strain_nu_ = g.table().column("phi_nu_plane_strain");
    if (strain_E_ < 0 || strain_nu_ < 0)
      throw InputError(file_problem(source_, "not a table of elastic constants (no plane-strain E, nu)"));
    use_[kE] = t.E.has_value();
    use_[kNu] = t.nu.has_value();
    use_[kCl] = t.c_l.has_value();
    use_[kCs] = t.c_s.has_value();
    rho_ = t.rho();
    setup_axes();
    if (t.ep.fixed) ep_fixed_ = t.ep.fixed;
    if (t.ep.min) ep_min_ = t.ep.min;
    if (t.ep.max) ep_max_ = t.ep.max;
    if (t.nu) shapes_.push_back({"nu (" + plane + ")", t.nu->value});
    if (t.c_l && t.c_s) shapes_.push_back({"c_l / c_s", t.c_l->value / t.c_s->value});
    if (t.E && t.c_s) shapes_.push_back({"E / (rho c_s^2)", t.E->value / (rho_ * sq(t.c_s->value))});
    if (t.E && t.c_l) shapes_.push_back({"E / (rho c_l^2)", t.E->value / (rho_ * sq(t.c_l->value))});
    const int n_scale = int(use_[kE]) + int(use_[kCl]) + int(use_[kCs]);
    n_shape_ = std::min(1, int(use_[kNu]) + n_scale - 1);
    n_equations_ = n_shape_ + (ep_fixed_ ? 1 : 0);
  }

  std::size_t dims() const { return free_.size(); }
  const std::vector<FreeAxis>& free() const { return free_; }
  bool under_determined() const { return static_cast<int>(free_.size()) > n_equations_; }
  const std::vector<Shape>& shapes() const { return shapes_; }
  int n_shape() const { return n_shape_; }
  double rho() const { return rho_; }
  Model model() const { return model_; }
  const std::string& source() const { return source_; }
  const GridInterpolator& grid() const { return g_; }
  bool has_ep_constraint() const { return ep_fixed_ || ep_min_ || ep_max_; }
  double shift[4] = {0, 0, 0, 0};  // added to the columns (uncertainty re-solves)

  // The grid point of scaled free coordinates u.
  std::vector<double> point(const std::vector<double>& u) const {
    std::vector<double> x = base_;
    for (std::size_t i = 0; i < free_.size(); ++i) {
      const FreeAxis& f = free_[i];
      x[static_cast<std::size_t>(f.axis)] = from_coord(f.scale, f.lo + u[i] * (f.hi - f.lo));
    }
    return x;
  }

  Eval eval(const std::vector<double>& u) const {
    const std::vector<double> x = point(u);
    Eval e;
    for (int c = 0; c < 4; ++c)
      if (use_[c] || c == kE) e.phi[c] = column(c, x) + shift[c];
    // kn: weighted least squares in log kn of the scale targets (see the header).
    double sw = 0, swl = 0;
    if (use_[kE] && e.phi[kE] > 0) {
      const double w = 1 / sq(t_.E->tolerance);
      sw += w;
      swl += w * std::log(t_.E->value / e.phi[kE]);
    }
    for (const int c : {kCl, kCs})
      if (use_[c] && e.phi[c] > 0) {
        const TargetValue& tv = c == kCl ? *t_.c_l : *t_.c_s;
        const double w = 0.25 / sq(tv.tolerance);
        sw += w;
        swl += w * std::log(rho_ * sq(tv.value) / sq(e.phi[c]));
      }
    if (sw == 0) return e;  // a degenerate point (Phi <= 0): no scale, infinite misfit
    e.kn = std::exp(swl / sw);
    double misfit = 0, maxr = 0;
    auto add = [&](double r, double tol) {
      misfit += sq(r / tol);
      maxr = std::max(maxr, std::abs(r / tol));
    };
    if (use_[kE]) add(e.kn * e.phi[kE] / t_.E->value - 1, t_.E->tolerance);
    if (use_[kNu]) add(e.phi[kNu] - t_.nu->value, t_.nu->tolerance);
    if (use_[kCl]) add(std::sqrt(e.kn / rho_) * e.phi[kCl] / t_.c_l->value - 1, t_.c_l->tolerance);
    if (use_[kCs]) add(std::sqrt(e.kn / rho_) * e.phi[kCs] / t_.c_s->value - 1, t_.c_s->tolerance);
    e.max_residual = maxr;
    e.misfit = misfit;
    if (model_ == Model::ddem) {
      const double knep = x[static_cast<std::size_t>(kn_axis_)];
      e.ep = e.kn / knep;
      if (ep_fixed_) e.h_eq = std::log(e.ep / *ep_fixed_);
      if (ep_min_) e.g_lo = std::log(*ep_min_ / e.ep);
      if (ep_max_) e.g_hi = std::log(e.ep / *ep_max_);
    }
    return e;
  }

  // Misfit plus the Ep constraints as a penalty (the global stage).
  double penalised(const std::vector<double>& u) const {
    const Eval e = eval(u);
    return e.misfit + sq(e.h_eq / kEpPenaltyScale) + sq(std::max(0.0, e.g_lo) / kEpPenaltyScale) +
           sq(std::max(0.0, e.g_hi) / kEpPenaltyScale);
  }

  bool constraints_ok(const Eval& e) const {
    return std::abs(e.h_eq) <= kEpTolerance && e.g_lo <= 1e-9 && e.g_hi <= 1e-9;
  }
  bool reaches(const Eval& e) const {
    return std::isfinite(e.misfit) && e.max_residual <= 1 && constraints_ok(e);
  }

  // The primary shape residual (family roots): the first shape quantity minus its target, or
  // the Ep equality when there is no shape quantity.
  double primary(const std::vector<double>& u) const {
    if (!shapes_.empty()) return shape_value(0, u) - shapes_[0].target;
    if (ep_fixed_) return eval(u).h_eq;
    return 0;
  }
  double shape_value(std::size_t s, const std::vector<double>& u) const {
    const std::vector<double> x = point(u);
    auto v = [&](int c) { return column(c, x) + shift[c]; };
    const std::string& n = shapes_[s].name;
    if (n.rfind("nu", 0) == 0) return v(kNu);
    if (n == "c_l / c_s") return v(kCl) / v(kCs);
    if (n == "E / (rho c_s^2)") return v(kE) / sq(v(kCs));
    return v(kE) / sq(v(kCl));
  }

  Candidate candidate(const std::vector<double>& u) const {
    const Eval e = eval(u);
    const std::vector<double> x = point(u);
    Candidate c;
    c.micro.plane = table_plane();
    c.micro.kt_over_kn = x[static_cast<std::size_t>(kt_axis_)];
    c.micro.kn_over_ep = model_ == Model::ddem ? x[static_cast<std::size_t>(kn_axis_)] : 0;
    c.micro.nu_p = model_ == Model::ddem ? x[static_cast<std::size_t>(nu_axis_)] : 0;
    c.kn = e.kn;
    c.kt = c.micro.kt_over_kn * e.kn;
    c.ep = model_ == Model::ddem ? e.ep : 0;
    c.misfit = e.misfit;
    c.max_residual = e.max_residual;
    return c;
  }

  // The column shift equivalent to one target tolerance (E, c: relative; nu: absolute).
  double tolerance_shift(int c, const std::vector<double>& u) const {
    const double v = column(c, point(u));
    switch (c) {
      case kE: return t_.E ? t_.E->tolerance * std::abs(v) : 0;
      case kNu: return t_.nu ? t_.nu->tolerance : 0;
      case kCl: return t_.c_l ? t_.c_l->tolerance * std::abs(v) : 0;
      case kCs: return t_.c_s ? t_.c_s->tolerance * std::abs(v) : 0;
      default: return 0;
    }
  }

  // The value of quantity c at grid point x (wave speeds: see speed_over_sqrt_kn_rho).
  double column(int c, const std::vector<double>& x) const {
    if (c == kE || c == kNu) return g_.value(cols_[c], x);
    return speed_over_sqrt_kn_rho(c == kCl, g_.value(strain_E_, x), g_.value(strain_nu_, x));
  }

  // Interpolated statistics of a column at u (uncertainty). For the wave speeds, the table's own
  // speed columns: their realisation scatter is the speeds', and their leave-one-out error bounds
  // that of the derived value.
  Interpolated stats(int c, const std::vector<double>& u) const { return g_.at(cols_[c], point(u)); }
  bool uses(int c) const { return use_[c]; }

  Plane table_plane() const {
    for (const auto& [k, v] : g_.table().family)
      if (k == "plane") return parse_plane(v).value_or(Plane::plane_strain);
    return Plane::plane_strain;
  }

  // Scaled coordinate of a value on a free axis.
  double scaled(std::size_t i, double value) const {
    const FreeAxis& f = free_[i];
    return f.hi > f.lo ? (to_coord(f.scale, value) - f.lo) / (f.hi - f.lo) : 0;
  }

 private:
  static double sq(double v) { return v * v; }

  void setup_axes() {
    std::vector<Problem> problems;
    const auto& axes = g_.axes();
    base_.assign(axes.size(), 0);
    // Micro axes the table must vary, by model.
    const std::vector<std::string> micro = model_ == Model::dem
                                               ? std::vector<std::string>{"kt_over_kn"}
                                               : std::vector<std::string>{"kt_over_kn", "kn_over_ep", "nu_p"};
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::string& n = axes[a].name;
      if (n != "porosity" && std::find(micro.begin(), micro.end(), n) == micro.end())
        problems.push_back(file_problem(source_, "axis " + n + " cannot be calibrated against (a " +
                                                     std::string(to_string(model_)) + " table varies porosity and " +
                                                     (model_ == Model::dem ? "kt_over_kn" : "kt_over_kn, kn_over_ep, nu_p") +
                                                     ")"));
    }
    // The porosity: an axis (interpolated) or the table's single value.
    const int pa = g_.axis("porosity");
    if (pa >= 0) {
      const auto& nodes = axes[static_cast<std::size_t>(pa)].nodes;
      if (t_.porosity < nodes.front() || t_.porosity > nodes.back())
        problems.push_back({"/porosity", format_number(t_.porosity),
                            "outside the table's [" + format_number(nodes.front()) + ", " + format_number(nodes.back()) +
                                "] (" + source_ + ")"});
      base_[static_cast<std::size_t>(pa)] = t_.porosity;
    } else {
      bool found = false;
      for (const auto& [k, v] : g_.fixed())
        if (k == "porosity") {
          found = true;
          if (std::abs(v - t_.porosity) > 1e-12)
            problems.push_back({"/porosity", format_number(t_.porosity),
                                "the table holds porosity " + format_number(v) + " only (" + source_ + ")"});
        }
      if (!found) {
        // A table without a porosity axis: its family's single porosity.
        for (const auto& [k, v] : g_.table().family)
          if (k == "porosity" && std::abs(std::stod(v) - t_.porosity) > 1e-12)
            problems.push_back({"/porosity", format_number(t_.porosity),
                                "the table holds porosity " + v + " only (" + source_ + ")"});
      }
    }
    // Micro axes: free (box, intersected with bounds) or fixed.
    auto fixed_value = [&](const std::string& name, double& out) {
      for (const auto& [k, v] : g_.fixed())
        if (k == name) {
          out = v;
          return true;
        }
      return false;
    };
    for (const std::string& name : micro) {
      const KnownParameter& k = name == "kt_over_kn" ? t_.kt_over_kn
                                : name == "kn_over_ep" ? t_.kn_over_ep
                                                       : t_.nu_p;
      const int a = g_.axis(name);
      const std::string at = "/known/" + name;
      if (a < 0) {
        double v = 0;
        if (!fixed_value(name, v)) {
          // Not in the table at all: the family's value (e.g. nu_p of a DEM table).
          for (const auto& [fk, fv] : g_.table().family)
            if (fk == name) v = std::stod(fv);
        }
        if (k.fixed && *k.fixed != v)
          problems.push_back({at, format_number(*k.fixed),
                              "outside the table (" + source_ + " holds " + name + " = " + format_number(v) + " only)"});
        continue;
      }
      const GridAxis& ax = axes[static_cast<std::size_t>(a)];
      const double lo = ax.nodes.front(), hi = ax.nodes.back();
      if (name == "kt_over_kn") kt_axis_ = a;
      if (name == "kn_over_ep") kn_axis_ = a;
      if (name == "nu_p") nu_axis_ = a;
      if (k.fixed) {
        if (*k.fixed < lo || *k.fixed > hi)
          problems.push_back({at, format_number(*k.fixed),
                              "outside the table's [" + format_number(lo) + ", " + format_number(hi) + "] (" + source_ + ")"});
        base_[static_cast<std::size_t>(a)] = *k.fixed;
        continue;
      }
      const double blo = k.min ? std::max(lo, *k.min) : lo, bhi = k.max ? std::min(hi, *k.max) : hi;
      if (blo > bhi) {
        problems.push_back({at, "[" + format_number(k.min ? *k.min : lo) + ", " + format_number(k.max ? *k.max : hi) + "]",
                            "bounds do not meet the table's [" + format_number(lo) + ", " + format_number(hi) + "] (" +
                                source_ + ")"});
        continue;
      }
      if (blo == bhi) {
        base_[static_cast<std::size_t>(a)] = blo;
        continue;
      }
      free_.push_back({a, name, ax.scale, to_coord(ax.scale, blo), to_coord(ax.scale, bhi)});
    }
    if (model_ == Model::dem) {
      // The DEM table must be the rigid-particle one.
      double v = 0;
      if (g_.axis("kn_over_ep") >= 0 || (fixed_value("kn_over_ep", v) && v != 0))
        problems.push_back(file_problem(source_, "not a DEM table (kn_over_ep is not 0)"));
    }
    if (kt_axis_ < 0 && problems.empty())
      problems.push_back(file_problem(source_, "the table has no kt_over_kn axis"));
    if (model_ == Model::ddem && (kn_axis_ < 0 || nu_axis_ < 0) && problems.empty())
      problems.push_back(file_problem(source_, "a DDEM table needs kn_over_ep and nu_p axes"));
    throw_if_any(problems);
  }

  const CalibrationTarget& t_;
  const GridInterpolator& g_;
  Model model_;
  std::string source_;
  int cols_[4] = {-1, -1, -1, -1};
  int strain_E_ = -1, strain_nu_ = -1;
  bool use_[4] = {false, false, false, false};
  double rho_ = 0;
  std::vector<double> base_;
  std::vector<FreeAxis> free_;
  int kt_axis_ = -1, kn_axis_ = -1, nu_axis_ = -1;
  std::optional<double> ep_fixed_, ep_min_, ep_max_;
  std::vector<Shape> shapes_;
  int n_shape_ = 0, n_equations_ = 0;
};

// ---- NLopt (C API: its return codes without exceptions) -------------------------------------

struct ObjectiveData {
  const Inversion* problem;
  bool penalised;
  int evaluations = 0;
  const std::vector<double>* anchor = nullptr;  // masked polish: the full point
  const std::vector<int>* mask = nullptr;       // free indices that move
};

std::vector<double> unmask(const ObjectiveData& d, const double* x, unsigned n) {
  if (!d.mask) return std::vector<double>(x, x + n);
  std::vector<double> u = *d.anchor;
  for (unsigned i = 0; i < n; ++i) u[static_cast<std::size_t>((*d.mask)[i])] = x[i];
  return u;
}

double objective(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto* d = static_cast<ObjectiveData*>(data);
  ++d->evaluations;
  const std::vector<double> u = unmask(*d, x, n);
  const double f = d->penalised ? d->problem->penalised(u) : d->problem->eval(u).misfit;
  return std::isfinite(f) ? f : 1e300;
}

double ep_equality(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  auto* d = static_cast<ObjectiveData*>(data);
  return d->problem->eval(unmask(*d, x, n)).h_eq;
}
double ep_lower(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  auto* d = static_cast<ObjectiveData*>(data);
  return d->problem->eval(unmask(*d, x, n)).g_lo;
}
double ep_upper(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  auto* d = static_cast<ObjectiveData*>(data);
  return d->problem->eval(unmask(*d, x, n)).g_hi;
}

struct StageRun {
  std::vector<double> u;
  NloptStage stage;
};

StageRun run_direct(const Inversion& p) {
  const unsigned n = static_cast<unsigned>(p.dims());
  nlopt_opt opt = nlopt_create(NLOPT_GN_DIRECT_L, n);
  ObjectiveData d{&p, true};
  std::vector<double> lo(n, 0.0), hi(n, 1.0), u(n, 0.5);
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_min_objective(opt, objective, &d);
  // DIRECT's budget: its boxes shrink by thirds, so 300 evaluations per dimension resolve a
  // 1e-3 box in 1D and a few 1e-2 in 3D; the polish does the rest.
  nlopt_set_maxeval(opt, 300 * static_cast<int>(n));
  nlopt_set_xtol_rel(opt, 1e-4);
  double f = 0;
  const nlopt_result r = nlopt_optimize(opt, u.data(), &f);
  nlopt_destroy(opt);
  return {u, {"GN_DIRECT_L", nlopt_result_word(r), d.evaluations, f}};
}

StageRun run_cobyla(const Inversion& p, const std::vector<double>& start,
                    const std::vector<int>* mask = nullptr) {
  std::vector<int> all;
  if (!mask) {
    for (std::size_t i = 0; i < p.dims(); ++i) all.push_back(static_cast<int>(i));
  }
  const std::vector<int>& m = mask ? *mask : all;
  const unsigned n = static_cast<unsigned>(m.size());
  nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, n);
  ObjectiveData d{&p, false, 0, &start, &m};
  std::vector<double> lo(n, 0.0), hi(n, 1.0), u(n);
  for (unsigned i = 0; i < n; ++i) u[i] = start[static_cast<std::size_t>(m[i])];
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_min_objective(opt, objective, &d);
  if (p.has_ep_constraint()) {
    nlopt_add_equality_constraint(opt, ep_equality, &d, kEpTolerance * 1e-2);
    nlopt_add_inequality_constraint(opt, ep_lower, &d, 1e-10);
    nlopt_add_inequality_constraint(opt, ep_upper, &d, 1e-10);
  }
  nlopt_set_xtol_abs1(opt, 1e-10);
  nlopt_set_ftol_abs(opt, 1e-14);
  nlopt_set_maxeval(opt, 2000);
  // A first step of a tenth of the box: COBYLA's simplex starts that large and shrinks.
  nlopt_set_initial_step1(opt, 0.05);
  double f = 0;
  const nlopt_result r = nlopt_optimize(opt, u.data(), &f);
  nlopt_destroy(opt);
  std::vector<double> full = start;
  for (unsigned i = 0; i < n; ++i) full[static_cast<std::size_t>(m[i])] = u[i];
  return {full, {"LN_COBYLA", nlopt_result_word(r), d.evaluations, f}};
}

// A regular scan of the free box: m points per dimension, first axis slowest.
std::vector<std::vector<double>> scan_points(std::size_t dims, std::size_t m) {
  std::vector<std::vector<double>> pts{{}};
  for (std::size_t d = 0; d < dims; ++d) {
    std::vector<std::vector<double>> next;
    for (const auto& p : pts)
      for (std::size_t k = 0; k < m; ++k) {
        auto q = p;
        q.push_back(m == 1 ? 0.5 : static_cast<double>(k) / static_cast<double>(m - 1));
        next.push_back(std::move(q));
      }
    pts.swap(next);
  }
  return pts;
}

std::size_t scan_size(std::size_t dims) { return dims <= 1 ? 41 : dims == 2 ? 21 : 11; }

double interior(const std::vector<double>& u) {
  double d = 1;
  for (const double v : u) d = std::min({d, v, 1 - v});
  return d;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

struct Solved {
  ModelAttempt attempt;
  std::vector<double> u;
  bool family = false;
  int root_axis = -1;  // family: the axis the chosen member's root was found along
  std::vector<Candidate> members;
  std::vector<std::vector<double>> member_u;
};

// Reachable range of each shape quantity over the free box (from a scan).
std::vector<ReachableRange> reachable(const Inversion& p, const std::vector<std::vector<double>>& scan) {
  std::vector<ReachableRange> out;
  for (std::size_t s = 0; s < p.shapes().size(); ++s) {
    ReachableRange r{p.shapes()[s].name, p.shapes()[s].target, kInf, -kInf};
    for (const auto& u : scan) {
      const double v = p.shape_value(s, u);
      r.min = std::min(r.min, v);
      r.max = std::max(r.max, v);
    }
    out.push_back(r);
  }
  return out;
}

Solved solve(const Inversion& p) {
  Solved s;
  s.attempt.model = p.model();
  s.attempt.table = p.source();
  const std::size_t d = p.dims();
  if (d == 0) {
    s.u = {};
    s.attempt.reachable = reachable(p, {s.u});  // one point: min = max
    s.attempt.best = p.candidate(s.u);
    s.attempt.feasible = p.reaches(p.eval(s.u));
    return s;
  }
  const auto scan = scan_points(d, scan_size(d));
  std::vector<double> values;
  values.reserve(scan.size());
  for (const auto& u : scan) values.push_back(p.penalised(u));
  s.attempt.reachable = reachable(p, scan);

  if (p.under_determined()) {
    // The family: roots of the primary residual on every axis-parallel edge of the scan grid.
    const std::size_t m = scan_size(d);
    std::vector<double> prim;
    prim.reserve(scan.size());
    for (const auto& u : scan) prim.push_back(p.primary(u));
    std::vector<std::size_t> stride(d, 1);
    for (std::size_t a = d - 1; a-- > 0;) stride[a] = stride[a + 1] * m;
    std::vector<int> axis_of;
    int evaluations = static_cast<int>(2 * scan.size());
    for (std::size_t k = 0; k < scan.size(); ++k)
      for (std::size_t a = 0; a < d; ++a) {
        const std::size_t ia = (k / stride[a]) % m;
        std::vector<double> u;
        if (p.shapes().empty() && !p.has_ep_constraint()) {
          // No shape equation at all (E alone): every scan point is a member.
          if (a == 0) u = scan[k];
        } else {
          if (ia + 1 >= m) continue;
          const std::size_t k2 = k + stride[a];
          const double f1 = prim[k], f2 = prim[k2];
          if (!(std::isfinite(f1) && std::isfinite(f2)) || (f1 > 0) == (f2 > 0)) continue;
          if (f1 == 0 && f2 == 0) continue;
          // Bisection in the scaled coordinate along axis a.
          double lo = scan[k][a], hi = scan[k2][a], flo = f1;
          u = scan[k];
          for (int it = 0; it < 40; ++it) {
            u[a] = 0.5 * (lo + hi);
            ++evaluations;
            const double f = p.primary(u);
            if ((f > 0) == (flo > 0)) {
              lo = u[a];
              flo = f;
            } else {
              hi = u[a];
            }
          }
          u[a] = 0.5 * (lo + hi);
        }
        if (u.empty()) continue;
        if (p.n_shape() >= 1 && p.has_ep_constraint()) {
          // The root satisfies the shape equation; the Ep constraint needs the polish.
          std::vector<int> mask;
          for (std::size_t i = 0; i < d; ++i) mask.push_back(static_cast<int>(i));
          const StageRun polished = run_cobyla(p, u, &mask);
          evaluations += polished.stage.evaluations;
          u = polished.u;
        }
        if (!p.reaches(p.eval(u))) continue;
        s.member_u.push_back(u);
        axis_of.push_back(static_cast<int>(a));
      }
    if (!s.member_u.empty()) {
      // Pick: the most interior member (ties: the earlier).
      std::size_t best = 0;
      for (std::size_t k = 1; k < s.member_u.size(); ++k)
        if (interior(s.member_u[k]) > interior(s.member_u[best])) best = k;
      s.family = true;
      s.u = s.member_u[best];
      s.root_axis = axis_of[best];
      for (const auto& u : s.member_u) s.members.push_back(p.candidate(u));
      s.attempt.best = p.candidate(s.u);
      s.attempt.feasible = true;
      s.attempt.stages.push_back({"family sampling (roots on a " + std::to_string(m) + "^" +
                                      std::to_string(d) + " grid, bisection)",
                                  std::to_string(s.member_u.size()) + " members", evaluations,
                                  s.attempt.best.misfit});
      return s;
    }
    // No member reaches the target: fall through to the best fit (infeasible report).
  }

  // Determined (or no family member): global stage, then polish from several starts.
  const StageRun global = run_direct(p);
  s.attempt.stages.push_back(global.stage);
  std::vector<std::vector<double>> starts = {global.u};
  std::vector<std::size_t> order(scan.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  // Three more starts: the best scan points at least a fifth of the box apart from the others.
  for (const std::size_t k : order) {
    if (starts.size() >= 4) break;
    bool far = true;
    for (const auto& st : starts) far = far && distance(st, scan[k]) > 0.2;
    if (far) starts.push_back(scan[k]);
  }
  NloptStage polish{"LN_COBYLA", "", 0, kInf};
  std::vector<double> best_u = global.u;
  double best_f = kInf;
  bool best_ok = false;
  for (const auto& st : starts) {
    const StageRun r = run_cobyla(p, st);
    polish.evaluations += r.stage.evaluations;
    const Eval e = p.eval(r.u);
    const bool ok = p.constraints_ok(e);
    const double f = e.misfit;
    // Prefer answers that satisfy the constraints, then the smaller misfit (ties: earlier).
    if ((ok && !best_ok) || (ok == best_ok && f < best_f)) {
      best_f = f;
      best_ok = ok;
      best_u = r.u;
      polish.result = r.stage.result;
      polish.misfit = f;
    }
  }
  polish.algorithm = "LN_COBYLA (" + std::to_string(starts.size()) + " starts)";
  s.attempt.stages.push_back(polish);
  s.u = best_u;
  s.attempt.best = p.candidate(s.u);
  s.attempt.feasible = p.reaches(p.eval(s.u));
  return s;
}

// The parameter shifts (added in quadrature over the columns) when each used column is shifted
// by shift_of(c); `worst` is the largest move in scaled coordinates.
struct Spread {
  double kt = 0, knep = 0, nu_p = 0, kn_rel = 0, ep_rel = 0, worst = 0;
};

template <class F>
Spread spread(Inversion& p, const Solved& s, F shift_of) {
  const Candidate base = p.candidate(s.u);
  std::vector<int> mask;
  if (s.family) {
    mask.push_back(s.root_axis);
  } else {
    for (std::size_t i = 0; i < p.dims(); ++i) mask.push_back(static_cast<int>(i));
  }
  Spread out;
  for (int c = 0; c < 4; ++c) {
    if (!p.uses(c)) continue;
    const double u = shift_of(c);
    if (!(u > 0)) continue;
    p.shift[c] = u;
    std::vector<double> moved = s.u;
    if (!mask.empty()) moved = run_cobyla(p, s.u, &mask).u;
    const Candidate c2 = p.candidate(moved);
    p.shift[c] = 0;
    out.kt += std::pow(c2.micro.kt_over_kn - base.micro.kt_over_kn, 2);
    out.knep += std::pow(c2.micro.kn_over_ep - base.micro.kn_over_ep, 2);
    out.nu_p += std::pow(c2.micro.nu_p - base.micro.nu_p, 2);
    out.kn_rel += std::pow(c2.kn / base.kn - 1, 2);
    if (base.ep > 0) out.ep_rel += std::pow(c2.ep / base.ep - 1, 2);
    for (std::size_t i = 0; i < moved.size(); ++i)
      out.worst = std::max(out.worst, std::abs(moved[i] - s.u[i]));
  }
  for (double* v : {&out.kt, &out.knep, &out.nu_p, &out.kn_rel, &out.ep_rel}) *v = std::sqrt(*v);
  return out;
}

Uncertainty propagate(Inversion& p, const Solved& s) {
  Uncertainty out;
  if (p.dims() == 0) out.note = "no free parameter: kn from the scale targets alone";
  const Spread table = spread(p, s, [&](int c) {
    const Interpolated st = p.stats(c, s.u);
    const double sd = std::isfinite(st.sd) ? st.sd : 0;
    return std::sqrt(sd * sd + st.loo_error * st.loo_error);
  });
  out.kt_over_kn = table.kt;
  out.kn_over_ep = table.knep;
  out.nu_p = table.nu_p;
  out.kn_rel = table.kn_rel;
  out.ep_rel = table.ep_rel;
  const Spread tol = spread(p, s, [&](int c) { return p.tolerance_shift(c, s.u); });
  out.tolerance_band = {tol.kt, tol.knep, tol.nu_p, tol.kn_rel, tol.ep_rel};
  if (table.worst > 0.1) {
    out.ill_posed = true;
    out.note = "ill-posed: a one-sigma change of the table moves the answer by " +
               format_number(std::round(table.worst * 100)) +
               " % of its axis range (the target depends weakly on it)";
  } else if (out.note.empty()) {
    out.note = std::string("1 sigma from the table's realisation scatter (sd of one table-sized sample) "
                           "and interpolation (leave-one-out) error") +
               (s.family ? ", along the family member's root axis with the other parameters held" : "");
  }
  return out;
}

// The nu range reachable at each porosity node of a table (suggestions for infeasible targets).
std::vector<std::string> porosity_suggestions(const CalibrationTarget& t, const GridInterpolator& g,
                                              Model model, const std::string& source) {
  std::vector<std::string> out;
  const int pa = g.axis("porosity");
  if (pa < 0 || !t.nu) return out;
  std::string reach;
  for (const double n : g.axes()[static_cast<std::size_t>(pa)].nodes) {
    CalibrationTarget t2 = t;
    t2.porosity = n;
    try {
      const Inversion p(t2, g, model, source);
      if (p.dims() == 0) continue;
      const auto r = reachable(p, scan_points(p.dims(), scan_size(p.dims())));
      if (!r.empty() && t.nu->value >= r[0].min - t.nu->tolerance &&
          t.nu->value <= r[0].max + t.nu->tolerance)
        reach += (reach.empty() ? "" : ", ") + format_number(n) + " (nu " + format_number(r[0].min) + " to " +
                 format_number(r[0].max) + ")";
    } catch (const InputError&) {
    }
  }
  if (!reach.empty())
    out.push_back(std::string(to_string(model)) + " reaches nu = " + format_number(t.nu->value) +
                  " at porosity " + reach);
  else
    out.push_back(std::string(to_string(model)) + " reaches nu = " + format_number(t.nu->value) +
                  " at none of the table's porosities");
  return out;
}

}  // namespace

std::string nlopt_result_word(int code) {
  switch (code) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval_reached";
    case NLOPT_FTOL_REACHED: return "ftol_reached";
    case NLOPT_XTOL_REACHED: return "xtol_reached";
    case NLOPT_MAXEVAL_REACHED: return "maxeval_reached";
    case NLOPT_MAXTIME_REACHED: return "maxtime_reached";
    case NLOPT_FAILURE: return "failure";
    case NLOPT_INVALID_ARGS: return "invalid_args";
    case NLOPT_OUT_OF_MEMORY: return "out_of_memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff_limited";
    case NLOPT_FORCED_STOP: return "forced_stop";
    default: return "unknown_code_" + std::to_string(code);
  }
}

Prediction predict(const GridInterpolator& g, const MicroParameters& micro, double kn,
                   double porosity, double rho) {
  std::vector<double> x(g.axes().size());
  for (std::size_t a = 0; a < x.size(); ++a) {
    const std::string& n = g.axes()[a].name;
    x[a] = n == "porosity" ? porosity : n == "kt_over_kn" ? micro.kt_over_kn
           : n == "kn_over_ep"                             ? micro.kn_over_ep
           : n == "nu_p"                                   ? micro.nu_p
                                                           : throw std::logic_error("predict: axis " + n);
  }
  auto col = [&](const char* name) {
    const int c = g.table().column(name);
    if (c < 0) throw InputError(Problem{"", "", std::string("the table has no column ") + name});
    return g.value(c, x);
  };
  Prediction p;
  p.E_plane_strain = kn * col("phi_E_plane_strain");
  p.nu_plane_strain = col("phi_nu_plane_strain");
  p.E_plane_stress = kn * col("phi_E_plane_stress");
  p.nu_plane_stress = col("phi_nu_plane_stress");
  const double scale = std::sqrt(kn / rho);
  p.c_l = scale * speed_over_sqrt_kn_rho(true, p.E_plane_strain / kn, p.nu_plane_strain);
  p.c_s = scale * speed_over_sqrt_kn_rho(false, p.E_plane_strain / kn, p.nu_plane_strain);
  return p;
}

CalibrationResult calibrate(const CalibrationTarget& target, const CalibrationTables& tables) {
  {
    const auto problems = check_target(target);
    if (!problems.empty()) throw InputError(problems).in_file(target.name);
  }
  // Which models to try, in order.
  const bool ddem_only = !target.ep.free() || !target.nu_p.free() ||
                         (target.kn_over_ep.fixed && *target.kn_over_ep.fixed > 0) ||
                         (target.kn_over_ep.min && *target.kn_over_ep.min > 0);
  std::vector<Model> models;
  if (target.model == ModelChoice::dem) models = {Model::dem};
  if (target.model == ModelChoice::ddem) models = {Model::ddem};
  if (target.model == ModelChoice::automatic) {
    if (!ddem_only && tables.dem) models.push_back(Model::dem);
    if (tables.ddem) models.push_back(Model::ddem);
  }
  std::vector<Problem> missing;
  for (const Model m : models)
    if ((m == Model::dem && !tables.dem) || (m == Model::ddem && !tables.ddem))
      missing.push_back({"/model", std::string(to_string(m)),
                         "no " + std::string(to_string(m)) + " table was given or found", target.name});
  if (models.empty()) missing.push_back(file_problem(target.name, "no table for any model that could reach the target"));
  throw_if_any(missing);

  CalibrationResult res;
  res.porosity = target.porosity;
  res.rho = target.rho();
  res.rho_p = target.rho_p();
  // Construct every inversion first, so that input problems of all tables are reported together.
  std::vector<Inversion> inversions;
  {
    std::vector<Problem> found;
    for (const Model m : models) {
      const GridInterpolator& g = m == Model::dem ? *tables.dem : *tables.ddem;
      const std::string& src = m == Model::dem ? tables.dem_source : tables.ddem_source;
      try {
        inversions.emplace_back(target, g, m, src);
      } catch (const InputError& e) {
        const InputError located = e.in_file(target.name);
        found.insert(found.end(), located.problems().begin(), located.problems().end());
      }
    }
    throw_if_any(found);
  }
  std::optional<Solved> chosen;
  std::size_t chosen_k = 0;
  for (std::size_t k = 0; k < inversions.size(); ++k) {
    Solved s = solve(inversions[k]);
    res.attempts.push_back(s.attempt);
    if (s.attempt.feasible) {
      chosen = std::move(s);
      chosen_k = k;
      break;
    }
    if (!chosen || s.attempt.best.max_residual < chosen->attempt.best.max_residual) {
      chosen = std::move(s);
      chosen_k = k;
    }
  }
  Inversion& p = inversions[chosen_k];
  const Solved& s = *chosen;
  res.feasible = s.attempt.feasible;
  res.model = p.model();
  res.answer = s.attempt.best;
  res.stages = s.attempt.stages;
  res.table = p.source();
  res.under_determined = p.under_determined();
  for (const auto& f : p.free()) res.free_axes.push_back(f.name);
  if (s.family) {
    // Report at most 200 members, evenly spread over the sampled ones (order kept).
    const std::size_t n = s.members.size(), keep = std::min<std::size_t>(n, 200);
    for (std::size_t k = 0; k < keep; ++k) res.family.push_back(s.members[k * n / keep]);
    res.pick_rule =
        "known values first; then the most interior member of the sampled family (largest "
        "distance to the faces of the free box in the tables' interpolation coordinates), the "
        "answer furthest from the table's edges; " +
        std::to_string(n) + " members sampled";
  }
  res.predicted = predict(p.grid(), res.answer.micro, res.answer.kn, res.porosity, res.rho);
  const YoungPoisson ep = {target.plane == Plane::plane_strain ? res.predicted.E_plane_strain
                                                               : res.predicted.E_plane_stress,
                           target.plane == Plane::plane_strain ? res.predicted.nu_plane_strain
                                                               : res.predicted.nu_plane_stress};
  const std::string reading = " (" + std::string(to_string(target.plane)) + ")";
  if (target.E) res.residuals.push_back({"E" + reading, "Pa", target.E->value, ep.E, target.E->tolerance * target.E->value});
  if (target.nu) res.residuals.push_back({"nu" + reading, "", target.nu->value, ep.nu, target.nu->tolerance});
  if (target.c_l) res.residuals.push_back({"c_l", "m/s", target.c_l->value, res.predicted.c_l, target.c_l->tolerance * target.c_l->value});
  if (target.c_s) res.residuals.push_back({"c_s", "m/s", target.c_s->value, res.predicted.c_s, target.c_s->tolerance * target.c_s->value});
  if (res.feasible) {
    res.uncertainty = propagate(p, s);
    return res;
  }
  // Infeasible: what would reach the target (the reachable ranges are in the attempts).
  const bool tried_ddem = std::find(models.begin(), models.end(), Model::ddem) != models.end();
  bool above = false;
  for (const auto& a : res.attempts)
    for (const auto& r : a.reachable)
      above = above || (r.quantity.rfind("nu", 0) == 0 && r.target > r.max);
  if (target.nu && above && !tried_ddem)
    res.suggestions.push_back("DDEM with nu_p above the target (nu_p > " + format_number(target.nu->value) +
                              ") reaches higher nu: model ddem or auto");
  for (const Model m : models) {
    const GridInterpolator& g = m == Model::dem ? *tables.dem : *tables.ddem;
    for (auto& line : porosity_suggestions(target, g, m, m == Model::dem ? tables.dem_source : tables.ddem_source))
      res.suggestions.push_back(line);
  }
  if (!target.nu_p.free() || !target.kt_over_kn.free() || !target.ep.free() || !target.kn_over_ep.free())
    res.suggestions.push_back("release the known (fixed or bounded) parameters");
  return res;
}

}  // namespace ddem
