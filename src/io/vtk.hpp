#pragma once
// Particle fields for ParaView (design.md §8): one VTK XML PolyData file (.vtp) per snapshot and a
// .pvd collection that gives each its time.
//
// Points: disc centres (current positions) with point data radius, displacement, velocity
// (full-step), rotation (with rotations), fixed, id. Lines (optional): bonds that do not cross a
// periodic boundary, with cell data normal_force and tangential_force (N; kn t h and kt t u_t) —
// bonds across a periodic boundary are left out of the picture because their other end is an
// image that has no point. DDEM (optional): point data strain and stress (Voigt xx, yy, xy
// tensor components; stress from the last force evaluation, tension positive, Pa). Use
// ParaView's Glyph filter (scale by radius) to draw discs.
#include <string>
#include <utility>
#include <vector>

#include "solve/system.hpp"

namespace ddem {

struct VtkOptions {
  bool bonds = true;    ///< bonds as lines with their forces
  bool strain = false;  ///< DDEM particle strain and stress
};

/// The text of a snapshot's .vtp file (written with write_text_file, io/output_dir.hpp, as every
/// output: whole or not at all).
std::string vtp_snapshot(const System& system, const VtkOptions& options);

/// The text of the .pvd collection; entries: (time, file name relative to the .pvd's folder).
std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries);

}  // namespace ddem
