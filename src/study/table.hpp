#pragma once
// The result of a study: one row per point and one aggregated row per grid point (over the
// packing realisations: mean, sample standard deviation, standard error), columns declared once
// by the experiment (study/experiments.hpp). io/table_json.* writes it as JSON (with provenance
// and the study) and CSV, and reads it back for queries and calibration.
//
// Timing is kept apart from the values (PointRow::seconds, AggregateRow::seconds): the values of
// a table are bit-identical whatever the job count, the sharding or how often the study was
// interrupted and resumed; its timings are not.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "study/experiments.hpp"
#include "study/study.hpp"

namespace ddem {

struct PointRow {
  std::string key;
  std::vector<Coordinate> coords;  ///< varied axes, realisation included (when > 1)
  bool ok = false;
  std::string reason;
  std::vector<double> values;  ///< one per column when ok
  double seconds = 0;
  std::string revision;  ///< git revision of the build that computed it ("unknown": not recorded)
};

struct AggregateRow {
  std::vector<Coordinate> coords;  ///< varied axes without the realisation
  std::size_t n_ok = 0, n_failed = 0;
  std::vector<double> mean, sd, se;  ///< per column over the ok realisations (NaN if none; sd, se
                                     ///< NaN with one)
  std::vector<std::string> failures;  ///< reasons of the failed realisations
  double seconds = 0;                 ///< summed over its points
};

struct Table {
  ExperimentKind experiment = ExperimentKind::elastic;
  std::vector<Column> columns;
  std::vector<std::string> axes;  ///< the varied axes in canonical order, without realisation
  /// The sample family and scale every point shares (design.md §6: generator, radii, bond
  /// tolerance, periodicity, size, reference kn and rho_p, fixed micro values): tables of
  /// different families are never mixed. Values in canonical number form.
  std::vector<std::pair<std::string, std::string>> family;
  std::vector<PointRow> points;
  std::vector<AggregateRow> rows;
  std::size_t realisations = 1;

  /// Index of a column by name, or -1.
  int column(const std::string& name) const;
  std::size_t failed_points() const;
};

/// The family entries of a study (see Table::family).
std::vector<std::pair<std::string, std::string>> study_family(const StudySpec& spec);

/// The table of `points` with their outcomes (same order, one each). Rows aggregate the points
/// that differ only in their realisation, in the order of first appearance.
Table make_table(const StudySpec& spec, const std::vector<Point>& points,
                 const std::vector<PointRow>& outcomes);

}  // namespace ddem
