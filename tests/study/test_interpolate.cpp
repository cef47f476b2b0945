// study/interpolate.hpp: PCHIP on table grids, exactness, monotonicity, leave-one-out, errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "study/interpolate.hpp"

using namespace ddem;

namespace {

// A row of exact values: the given means, no scatter, one realisation.
AggregateRow exact_row(std::vector<Coordinate> coords, std::vector<double> mean) {
  AggregateRow r;
  r.coords = std::move(coords);
  r.sd = r.se = std::vector<double>(mean.size(), 0.0);
  r.mean = std::move(mean);
  r.n_ok = 1;
  return r;
}

// A table on a grid of kt_over_kn x kn_over_ep (log) x porosity with one column f(x).
template <class F>
Table grid_table(const std::vector<double>& a, const std::vector<double>& k,
                 const std::vector<double>& n, F f) {
  Table t;
  t.columns = {{"f", ""}};
  t.axes = {"porosity", "kt_over_kn", "kn_over_ep"};
  for (const double pn : n)
    for (const double pa : a)
      for (const double pk : k) {
        AggregateRow r;
        r.coords = {{"porosity", pn}, {"kt_over_kn", pa}, {"kn_over_ep", pk}};
        r.mean = {f(pa, pk, pn)};
        r.sd = {0.01};
        r.se = {0.005};
        r.n_ok = 4;
        t.rows.push_back(r);
      }
  return t;
}

}  // namespace

TEST_CASE("pchip: exact on linear data, monotone on monotone data, no overshoot") {
  const std::vector<double> x = {0, 0.1, 0.3, 0.35, 1.0};
  std::vector<double> y;
  for (const double v : x) y.push_back(2 - 3 * v);
  for (double t = 0; t <= 1; t += 0.01) CHECK(std::abs(pchip(x, y, t) - (2 - 3 * t)) < 1e-14);
  // A step-like monotone set: the interpolant stays within the data's range and monotone.
  const std::vector<double> ys = {0, 0, 1, 1, 1};
  double prev = -1;
  for (double t = 0; t <= 1; t += 0.001) {
    const double v = pchip(x, ys, t);
    CHECK(v >= -1e-15);
    CHECK(v <= 1 + 1e-15);
    CHECK(v >= prev - 1e-15);
    prev = v;
  }
}

TEST_CASE("interpolation: exact on multilinear data in the axes' coordinates") {
  // Multilinear in (sqrt kt_over_kn, log10 kn_over_ep, porosity), the interpolation
  // coordinates: PCHIP reproduces every grid line's linear data, so the tensor product is exact
  // to round-off.
  auto f = [](double kt, double k, double n) {
    const double a = std::sqrt(kt);
    const double l = std::log10(k);
    return 1 + 2 * a - 0.5 * l + 3 * n + 0.7 * a * l - 1.1 * a * n + 0.4 * l * n + 0.9 * a * l * n;
  };
  const Table t = grid_table({0, 0.1, 0.25, 0.5, 1, 2}, {1e-3, 1e-2, 0.1, 1, 10, 100},
                             {0.05, 0.1013, 0.16}, f);
  const GridInterpolator g(t);
  REQUIRE(g.axes().size() == 3);
  CHECK(g.axes()[2].scale == AxisScale::log10);
  CHECK(g.axes()[1].scale == AxisScale::sqrt);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ua(0, 2), ul(-3, 2), un(0.05, 0.16);
  for (int k = 0; k < 200; ++k) {
    const double a = ua(rng), kk = std::pow(10.0, ul(rng)), n = un(rng);
    const std::vector<double> x = {n, a, kk};
    CHECK(std::abs(g.value(0, x) - f(a, kk, n)) < 1e-12);
  }
  // Leave-one-out of exact multilinear data is zero.
  CHECK(g.leave_one_out(0).max_abs < 1e-12);
}

TEST_CASE("interpolation: a smooth function's error falls like h^3, and LOO bounds it") {
  // Smooth in the interpolation coordinate sqrt(kt/kn) = a.
  auto f = [](double kt, double, double) {
    const double a = std::sqrt(kt);
    return std::sqrt(1 + a) * std::exp(-a);
  };
  std::vector<double> coarse, fine;  // uniform in the coordinate sqrt(kt/kn)
  for (int i = 0; i <= 10; ++i) coarse.push_back(0.01 * i * i);
  for (int i = 0; i <= 20; ++i) fine.push_back(0.0025 * i * i);
  const GridInterpolator gc(grid_table(coarse, {1.0}, {0.1}, f));
  const GridInterpolator gf(grid_table(fine, {1.0}, {0.1}, f));
  double ec = 0, ef = 0;
  for (double a = 0; a <= 1; a += 0.0037) {
    ec = std::max(ec, std::abs(gc.value(0, {a}) - f(a, 0, 0)));
    ef = std::max(ef, std::abs(gf.value(0, {a}) - f(a, 0, 0)));
  }
  // O(h^3) (PCHIP's limiter costs the fourth order): halving h cuts the error by ~8; 4 allows
  // for the end slopes' lower order.
  CHECK(ec / ef > 4);
  // LOO predicts each node from twice the spacing, so it bounds the error at the table's own.
  CHECK(gc.leave_one_out(0).max_abs >= ec);
}

TEST_CASE("leave-one-out per axis: a table names the axis that is too coarse") {
  // Linear in porosity (exact along it), curved in sqrt(kt/kn) (the cubic term is not
  // reproduced from twice the spacing), so every LOO error is along kt_over_kn.
  auto f = [](double kt, double k, double n) {
    const double a = std::sqrt(kt);
    return 1 + a * a * a + 0.3 * std::log10(k) + 2 * n;
  };
  const GridInterpolator g(grid_table({0, 0.04, 0.16, 0.36, 0.64, 1}, {0.1, 1, 10},
                                      {0.05, 0.1, 0.15, 0.2}, f));
  const LooStats s = g.leave_one_out(0);
  REQUIRE(s.by_axis.size() == 3);
  double along_kt = -1;
  for (const auto& [axis, e] : s.by_axis) {
    if (axis == "kt_over_kn") along_kt = e.max_abs;
    else CHECK(e.max_abs < 1e-12);  // porosity and log10 kn_over_ep: linear, exact
  }
  CHECK(along_kt > 1e-4);
  CHECK(s.max_abs == along_kt);  // a node's error is its largest over the axes
  // The worst nodes are along kt/kn, in falling error / sd (the sd is the same everywhere here),
  // the first being the node of the largest error.
  const auto worst = g.worst_nodes(0, 5);
  REQUIRE(worst.size() == 5);
  CHECK(worst.front().error == along_kt);
  for (std::size_t k = 0; k < worst.size(); ++k) {
    CHECK(worst[k].axis == "kt_over_kn");
    CHECK(worst[k].sd == 0.01);
    if (k > 0) CHECK(worst[k].error <= worst[k - 1].error);
  }
  // Every node interior to an axis, once per such axis: kt/kn (4 of 6 x 3 x 4), kn/Ep (6 x 1 of
  // 3 x 4), porosity (6 x 3 x 2 of 4).
  CHECK(g.worst_nodes(0, 100000).size() == 4 * 3 * 4 + 6 * 1 * 4 + 6 * 3 * 2);
  const Interpolated v = g.at(0, {0.12, 0.5, 2.0});
  CHECK(v.loo_axis == "kt_over_kn");
  CHECK(v.loo_error > 0);
}

TEST_CASE("leave-one-out against the realisation scatter: noise alone stays below the sd") {
  // Linear data whose means carry the noise of 4 realisations (se = sd / 2): a perfect
  // interpolant's LOO error is then the noise of its node and of the neighbours it interpolates
  // from, about sqrt(1.5) se, above the standard error and below the standard deviation
  // (interpolate.hpp: why the table is judged against the sd).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 0.005);
  std::vector<double> kt, n;
  for (int i = 0; i <= 30; ++i) kt.push_back(0.001 * i * i);  // uniform in sqrt(kt/kn)
  for (int i = 0; i <= 30; ++i) n.push_back(0.05 + 0.005 * i);
  const GridInterpolator g(grid_table(kt, {1.0}, n, [&](double k, double, double p) {
    return 1 + 2 * std::sqrt(k) - 3 * p + noise(rng);
  }));
  const LooStats s = g.leave_one_out(0);
  CHECK(s.median_sd == 0.01);
  CHECK(s.rms_abs / s.median_se > 1);  // no table of noisy means passes against the se
  CHECK(s.median_over_sd > 0.3);
  CHECK(s.median_over_sd < 1);
  CHECK(s.share_above_sd < 0.5);
  // A wiggle along porosity that the grid does not resolve (wavelength 6 spacings) stands out
  // against the same scatter.
  const GridInterpolator curved(grid_table(kt, {1.0}, n, [&](double k, double, double p) {
    return 1 + 2 * std::sqrt(k) - 3 * p + 0.1 * std::sin(2 * M_PI * p / 0.03) + noise(rng);
  }));
  const LooStats c = curved.leave_one_out(0);
  for (const auto& [axis, e] : c.by_axis)
    if (axis == "porosity") {
      CHECK(e.median_over_sd > 1);
      CHECK(e.share_above_sd > 0.5);
    }
}

TEST_CASE("interpolation: moduli as compliances and speeds as 1/c^2 along kn/Ep and nu_p") {
  // Particles in series with the contacts: 1/Phi affine in kn/Ep (and here in nu_p), the
  // shipped tables' structure (study/interpolate.hpp). A modulus column interpolates such data
  // exactly, a speed column c = sqrt(Phi) too; the same data as a column of no quantity (PCHIP
  // in log10 kn/Ep) do not, which makes the check able to fail. A line with a zero value is
  // interpolated as values (no division by zero).
  auto compliance = [](double kt, double k, double nu) { return (1 + kt) * (2 + 3 * k + 0.5 * nu); };
  Table t;
  t.columns = {{"m", "", Quantity::modulus}, {"c", "", Quantity::speed}, {"o", ""}, {"z", "", Quantity::modulus}};
  t.axes = {"kt_over_kn", "kn_over_ep", "nu_p"};
  const std::vector<double> kt = {0, 0.25, 1}, ke = {1e-3, 1e-2, 0.1, 1, 10, 100}, nu = {0, 0.2, 0.49};
  for (const double a : kt)
    for (const double k : ke)
      for (const double n : nu) {
        const double m = 1 / compliance(a, k, n);
        t.rows.push_back(exact_row({{"kt_over_kn", a}, {"kn_over_ep", k}, {"nu_p", n}},
                                   {m, std::sqrt(m), m, k == 1 ? 0.0 : m}));
      }
  const GridInterpolator g(t);
  double worst_other = 0;
  for (const double k : {2e-3, 0.03, 0.5, 3.0, 42.0})
    for (const double n : {0.07, 0.3, 0.45}) {
      const double m = 1 / compliance(0.25, k, n);
      CHECK(std::abs(g.value(0, {0.25, k, n}) / m - 1) < 1e-12);
      CHECK(std::abs(g.value(1, {0.25, k, n}) / std::sqrt(m) - 1) < 1e-12);
      worst_other = std::max(worst_other, std::abs(g.value(2, {0.25, k, n}) / m - 1));
      CHECK(std::isfinite(g.value(3, {0.25, k, n})));
    }
  CHECK(worst_other > 1e-3);
  for (const auto& [axis, e] : g.leave_one_out(0).by_axis)  // kt/kn: values in sqrt(kt/kn), not exact
    if (axis != "kt_over_kn") CHECK(e.max_rel < 1e-12);
}

TEST_CASE("interpolation: outside the table is an error naming the axis and its range") {
  const GridInterpolator g(grid_table({0, 0.5, 1}, {0.01, 1}, {0.1, 0.2}, [](double a, double, double) { return a; }));
  CHECK(std::isnan(g.value(0, {0.15, 1.2, 0.1})));
  try {
    g.at(0, {0.15, 1.2, 0.1});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.lines().front() ==
          "kt_over_kn = 1.2: outside the table, which covers [0, 1]; nothing is extrapolated");
  }
  CHECK_THROWS_WITH(g.at(0, {0.25, 0.5, 0.1}), Catch::Contains("porosity = 0.25"));
}

TEST_CASE("interpolation: a failed node is an error that says so, a partial grid is refused") {
  Table t = grid_table({0, 0.5, 1}, {1.0}, {0.1}, [](double a, double, double) { return a; });
  t.rows[1].mean = {std::nan("")};
  t.rows[1].failures = {"numerical failure: floppy"};
  const GridInterpolator g(t);
  CHECK_THROWS_WITH(g.at(0, {0.25}), Catch::Contains("numerical failure: floppy"));
  Table partial = grid_table({0, 0.5, 1}, {0.01, 1}, {0.1}, [](double a, double, double) { return a; });
  partial.rows.pop_back();  // (kt/kn 1, kn/Ep 1) is missing, (1, 0.01) is not
  CHECK_THROWS_WITH(GridInterpolator(partial), Catch::Contains("1 of the 6 grid points have no row"));
}

TEST_CASE("interpolation: a derived column is its function of its inputs' interpolated values") {
  // K and mu in series with the particles (compliances affine in kn/Ep: interpolated exactly);
  // nu = (K - mu) / (2 K) of them is not affine in anything the grid knows, so as a column of its
  // own it carries an interpolation error, while derived from K and mu it is exact, at a query
  // and in the leave-one-out alike. The column "nu_copy" holds the same values, not derived.
  auto nu_of = [](double k, double mu) { return (k - mu) / (2 * k); };
  Table t;
  t.columns = {{"K", "", Quantity::modulus},
               {"mu", "", Quantity::modulus},
               {"nu", "", Quantity::other, {"K", "mu", [](double k, double mu) { return (k - mu) / (2 * k); }}},
               {"nu_copy", ""}};
  t.axes = {"kn_over_ep", "nu_p"};
  auto bulk = [](double k, double n) { return 1 / (0.5 + (1 + n) * k); };
  auto shear = [](double k, double n) { return 1 / (1.5 + (2 - n) * k); };
  for (const double k : {1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0})
    for (const double n : {0.0, 0.2, 0.49}) {
      const double nu = nu_of(bulk(k, n), shear(k, n));
      t.rows.push_back(exact_row({{"kn_over_ep", k}, {"nu_p", n}}, {bulk(k, n), shear(k, n), nu, nu}));
    }
  const GridInterpolator g(t);
  double worst_copy = 0;
  for (const double k : {2e-3, 0.03, 0.5, 3.0, 42.0})
    for (const double n : {0.07, 0.3, 0.45}) {
      const double nu = nu_of(bulk(k, n), shear(k, n));
      CHECK(std::abs(g.value(2, {k, n}) - nu) < 1e-12);
      CHECK(std::abs(g.at(2, {k, n}).value - nu) < 1e-12);
      worst_copy = std::max(worst_copy, std::abs(g.value(3, {k, n}) - nu));
    }
  CHECK(worst_copy > 1e-3);  // the check can fail: the same data, interpolated as values, are not exact
  CHECK(g.leave_one_out(2).max_abs < 1e-12);
  CHECK(g.leave_one_out(3).max_abs > 1e-3);
}

TEST_CASE("interpolation: a table without rows, an axis without values or a row without a coordinate is refused") {
  // Each once read a grid axis with no nodes (nodes.front() of an empty vector: a segfault of
  // ddem table query / loo) or placed a row at the first node of an axis it does not give.
  const auto f = [](double a, double, double) { return 1 + a; };
  Table empty = grid_table({0.1, 0.5}, {1}, {0.1, 0.2}, f);
  empty.rows.clear();
  CHECK_THROWS_WITH(GridInterpolator(empty), Catch::Contains("no rows"));
  Table extra = grid_table({0.1, 0.5}, {1}, {0.1, 0.2}, f);
  extra.axes.push_back("nu_p");
  CHECK_THROWS_WITH(GridInterpolator(extra), Catch::Contains("axes/nu_p") && Catch::Contains("no row has a value"));
  Table partial = grid_table({0.1, 0.5}, {1}, {0.1, 0.2}, f);
  partial.rows[3].coords.erase(partial.rows[3].coords.begin());  // its porosity
  CHECK_THROWS_WITH(GridInterpolator(partial), Catch::Contains("rows/3") && Catch::Contains("not a grid table"));
  CHECK_NOTHROW(GridInterpolator(grid_table({0.1, 0.5}, {1}, {0.1, 0.2}, f)));
}
