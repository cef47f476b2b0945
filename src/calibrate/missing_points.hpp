#pragma once
// Table points a calibration needs that no shipped table holds (design.md §6: never
// extrapolate): a porosity outside (or, for a custom family, any porosity of) the tables, is
// computed with the study runner. This builds the typed study; io/ runs it into a study folder
// inside the calibration's output folder (journaled: a second run reuses it as a cache).
#include <optional>
#include <string>

#include "calibrate/target.hpp"
#include "calibrate/verify.hpp"
#include "study/table.hpp"

namespace ddem {

/// Largest study this computes on its own (points x discs); beyond, the caller is told to run
/// a study (ddem study) and pass its table with --tables.
constexpr double kMaxMissingWork = 1e6;

/// The study of the points that cover `porosity` for the model table `like` (its grid of micro
/// axes, its family: radii, bond tolerance, cell size, realisations), or, with a custom family,
/// that family's. The porosity is an axis of one value (so the table's rows record it).
StudySpec missing_points_study(const Table& like, double porosity,
                               const std::optional<CustomFamily>& custom);

/// Points x discs of a study (its cost measure, compared with kMaxMissingWork).
double study_work(const StudySpec& spec);

}  // namespace ddem
