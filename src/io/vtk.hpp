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

void write_vtp_snapshot(const System& system, const std::string& path, const VtkOptions& options);

/// entries: (time, file name relative to the .pvd's folder)
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace ddem
