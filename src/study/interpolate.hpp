#pragma once
// Interpolation of a study table on its grid (the micro-macro functions Phi(kt/kn, kn/Ep, nu_p,
// n) between table points), with a leave-one-out error estimate.
//
// Method: tensor-product monotone piecewise-cubic Hermite interpolation (PCHIP: Fritsch and
// Carlson's slope limiter with Fritsch–Butland weights, Brodlie's harmonic mean, and the
// shape-preserving three-point end slopes), applied axis by axis. Why:
//  * it is exact on multilinear data (on every grid line the slopes of linear data are its
//    secant), so it never does worse than multilinear interpolation on near-linear tables;
//  * its error is O(h^3) against O(h^2) for multilinear: with kt/kn in steps of 0.1 and
//    curved Phi_E, the difference is what decides whether interpolation error stays below the
//    realisation scatter;
//  * it is monotone between nodes where the data are (Phi_nu falls with kt/kn): calibration's
//    root of Phi_nu = nu stays unique where the table says it is, and no overshoot creates
//    spurious solutions; it is C1, so gradient-based polishing sees a continuous gradient.
// Coordinates and values, per column and axis (line_scale, the one place that decides them):
//  * moduli (C11, C22, C66, K, mu, Phi_E over kn) along kn_over_ep and nu_p: the reciprocal (a
//    compliance) in linear kn/Ep and nu_p. Why: the particles' compliance S_p = f(nu_p) / Ep
//    acts in series with the contacts', so 1 / Phi is close to affine in kn/Ep (exactly, in the
//    series limit). Measured on the shipped phi-ddem table (leave-one-out along kn_over_ep, rms
//    relative): Phi_E 6.4 % in log10 kn/Ep -> 0.20 % as 1 / Phi_E in kn/Ep; K along nu_p 27 %
//    -> 0.23 % (K diverges as nu_p -> 0.5; 1 / K does not);
//  * wave speeds (c = sqrt(M / rho)) along the same axes: 1 / c^2, for the same reason: c_s
//    1.3 % -> 0.12 %, c_l 1.2 % -> 0.34 % along kn_over_ep; c_l along nu_p 6.2 % -> 0.45 %;
//  * everything else (Phi_nu, C12, anisotropy, counts) along kn_over_ep: the value in log10 kn/Ep
//    (its tables are log-spaced over five decades);
//  * every column along the other axes: the value itself (the reciprocal measured worse there:
//    Phi_E along kt/kn 1.0 -> 1.6 %, along porosity 2.9 -> 6.8 %);
//  * a derived column (study/experiments.hpp: Derivation; the E and nu readings and the
//    continuum speeds of the elastic experiment, functions of K and mu) is not interpolated
//    itself: it is its function of its inputs' interpolated values, at a query and in the
//    leave-one-out alike. So E, nu, c_s and c_l of a query are those of one stiffness, and nu
//    inherits the compliances' accuracy: on the phi-ddem table (4 packings) the median LOO error
//    of Phi_nu over its sd along kn_over_ep fell from 0.90 (Phi_nu in log10 kn/Ep) to 0.03. At a
//    node the value is f(mean K, mean mu), not the mean of f: they differ at second order in the
//    scatter, by a median 1e-3 of the node's sd on the shipped tables and at most 0.5 sd (Phi_nu
//    at porosity 0.18, kt/kn 0, next to the rigidity loss, where K scatters by 44 %). E and the
//    speeds increase with K and mu, so they stay monotone where K and mu are; nu = (K - mu) / 2K
//    need not between nodes: on the shipped phi-dem it is monotone along kt/kn everywhere but
//    next to the rigidity loss, at porosity 0.17 between kt/kn 0 and 0.01, where K doubles and
//    nu rises by 5e-3 (0.4 of the node's sd) to kt/kn 0.001 before it falls.
// Where the values a line interpolates from (its window of nodes, or the whole line for the
// leave-one-out) are not all > 0 (a floppy network's zero modulus), they are interpolated as
// values. The transforms are monotone, so PCHIP's shape preservation holds
// for the column itself. Axis coordinates otherwise: kt_over_kn in sqrt(kt/kn): near-isostatic networks stiffen like the square root of the tangential stiffness
// (measured on the DEM table at porosity 0.16: Phi_E(kt) - Phi_E(0) grows 0.286, 0.122, 0.084
// over kt/kn 0-0.1-0.2-0.3, as sqrt does: 0.316, 0.131, 0.100), which a cubic in kt/kn cannot
// follow near 0 while one in sqrt(kt/kn) can; the other axes linearly. Axes with one value are fixed (not interpolated; a query must match them).
// Outside the grid nothing is extrapolated: an error names the axis and its covered range.
//
// Leave-one-out (LOO): each node interior along an axis with >= 3 nodes is predicted from that
// grid line without it (so from twice the local spacing) and compared with its value. This
// overestimates the error at the table's own spacing (by ~2^3 for a cubic's h^3 error): it is a
// conservative estimate. A query's error estimate is the largest LOO error of the nodes of its
// cell (0 where no node of the cell has one: lines with only two nodes), and the axis whose
// grid line gave it. The statistics are also kept per axis (LooStats::by_axis), so a table says
// which axis is too coarse: refine that one. Against the realisation scatter, node by node
// (LooErrors::median_over_sd, share_above_sd): the standard deviation over the packings, not the standard error of
// their mean, because even a perfect interpolant of the noisy means has a LOO error of about
// sqrt(1.5) standard errors (its own node's noise and half its two neighbours'): below the
// standard error no table could pass, while an interpolation error below the sd is lost in the
// packing-to-packing variation a user's own sample has.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "study/table.hpp"

namespace ddem {

/// The coordinate an axis is interpolated in.
enum class AxisScale { linear, log10, sqrt };

struct GridAxis {
  std::string name;
  std::vector<double> nodes;  ///< ascending, distinct
  AxisScale scale = AxisScale::linear;
};

/// The scale of an axis, for columns of no particular quantity (see the header).
AxisScale axis_scale(const std::string& name);

/// The transform of a column's values along a grid line (see the header).
enum class ValueScale { value, reciprocal, reciprocal_square };

/// How a column of quantity q is interpolated along axis `axis` (the one place; see the header).
struct LineScale {
  AxisScale coordinate = AxisScale::linear;
  ValueScale value = ValueScale::value;
};
LineScale line_scale(Quantity q, const std::string& axis);

/// A value at a query point.
struct Interpolated {
  double value = 0;      ///< interpolated mean over the realisations
  double loo_error = 0;  ///< absolute interpolation-error estimate (see the header)
  double sd = 0;         ///< realisation standard deviation, interpolated (multilinear)
  double se = 0;         ///< standard error of the mean, interpolated (multilinear)
  std::string loo_axis;  ///< the axis along which loo_error was found ("" if none)
};

/// Leave-one-out errors over a set of nodes.
struct LooErrors {
  std::size_t nodes = 0;  ///< nodes with a LOO estimate
  double max_abs = 0, rms_abs = 0;
  double max_rel = 0, rms_rel = 0;  ///< relative to |value|
  /// Against each node's own realisation scatter (its standard deviation over the packings), over
  /// the nodes that have one (> 0): the median of error / sd, and the share of nodes whose error
  /// exceeds their sd. Per node, because the scatter varies a thousandfold over a table (it grows
  /// towards the rigidity loss at high porosity and kt/kn 0, and nearly vanishes where soft
  /// particles carry the strain), as the error does. The median, not a mean: an sd from 3 or 4
  /// realisations is itself uncertain, and 1 / sd has no finite variance then (a chi
  /// distribution with 2 or 3 degrees of freedom), so a mean of the ratios is ruled by the few
  /// nodes whose packings happened to agree.
  double median_over_sd = 0, share_above_sd = 0;
};

struct LooStats : LooErrors {
  /// The same along each grid axis with >= 3 nodes alone (its name, in axes() order).
  std::vector<std::pair<std::string, LooErrors>> by_axis;
  /// The table's realisation scatter, for comparison: median and root mean square over its rows
  /// of the standard deviation and of the standard error of the mean.
  double median_sd = 0, median_se = 0, rms_sd = 0, rms_se = 0;
};

class GridInterpolator {
 public:
  /// From a table's aggregated rows. Throws InputError if the rows are not a full grid of the
  /// numeric varied axes (e.g. a Latin-hypercube table) or a string axis has several values.
  explicit GridInterpolator(const Table& table);

  const std::vector<GridAxis>& axes() const { return axes_; }
  /// Axes with one value: name and value.
  const std::vector<std::pair<std::string, double>>& fixed() const { return fixed_; }
  const Table& table() const { return table_; }

  /// Index of the grid axis `name`, or -1.
  int axis(const std::string& name) const;
  /// Whether x (one value per grid axis, in axes() order) is inside the grid; if not, `why`
  /// says which axis and its range.
  bool inside(const std::vector<double>& x, Problem* why = nullptr) const;

  /// Column `column` at x. Throws InputError outside the grid (the axis, its value and range)
  /// or where a node it needs failed (the point and its reason).
  Interpolated at(int column, const std::vector<double>& x) const;
  /// The interpolated mean alone (the same rules), cheap enough for an optimiser's inner loop.
  double value(int column, const std::vector<double>& x) const;

  /// Leave-one-out statistics of a column (header).
  LooStats leave_one_out(int column) const;

  /// A node's leave-one-out error along one axis, beside its realisation sd.
  struct LooNode {
    std::size_t row = 0;  ///< index into table().rows
    std::string axis;     ///< the axis the node was left out along
    double error = 0, sd = 0;
  };
  /// The `count` nodes of column `column` whose LOO error is largest against their own sd
  /// (error / sd, descending; nodes without an sd > 0 last, by error): where to refine.
  std::vector<LooNode> worst_nodes(int column, std::size_t count) const;

 private:
  Table table_;
  std::vector<GridAxis> axes_;
  std::vector<std::pair<std::string, double>> fixed_;
  std::vector<std::size_t> stride_;
  std::vector<std::size_t> row_of_;       ///< grid index (flat) -> table row
  /// Per column, per grid axis, per grid node: the LOO error along that axis; NaN where none.
  std::vector<std::vector<std::vector<double>>> loo_;
  std::vector<std::vector<LineScale>> line_;  ///< per column, per grid axis
  /// Per column: the two columns a derived one is a function of ({-1, -1}: not derived, or its
  /// inputs are not in the table).
  std::vector<std::array<int, 2>> inputs_;
  double coordinate(std::size_t a, double x) const;
  /// PCHIP of column c's values ys at the nodes xs (ascending) of axis a, at x.
  double line(std::size_t c, std::size_t a, const std::vector<double>& xs, std::vector<double> ys,
              double x) const;
  void locate(const std::vector<double>& x, std::vector<std::size_t>& cell) const;
  /// Column `column` at x in cell: eval, or a derived column's function of its inputs' evals.
  double mean(int column, const std::vector<double>& x, const std::vector<std::size_t>& cell) const;
  double eval(int column, const std::vector<double>& x, const std::vector<std::size_t>& cell,
              std::size_t axis, std::size_t base) const;
};

/// One-dimensional PCHIP through (x_k, y_k) (x ascending, n >= 2; n = 2 is linear) at t.
double pchip(const std::vector<double>& x, const std::vector<double>& y, double t);

}  // namespace ddem
