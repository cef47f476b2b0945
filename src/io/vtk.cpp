#include "io/vtk.hpp"

#include <sstream>

namespace ddem {
namespace {

template <class F>
void data_array(std::ostream& o, const char* name, int components, std::size_t n, F value) {
  o << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"" << components
    << "\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < components; ++c) o << value(i, c) << (c + 1 < components ? " " : "\n");
  }
  o << "</DataArray>\n";
}

}  // namespace

std::string vtp_snapshot(const System& s, const VtkOptions& options) {
  std::vector<std::size_t> lines;
  if (options.bonds)
    for (std::size_t b = 0; b < s.n_bonds(); ++b)
      if (s.img_x[b] == 0 && s.img_y[b] == 0) lines.push_back(b);
  const std::size_t n = s.n_particles();
  std::ostringstream o;  // ParaView's ASCII format, 10 digits
  o.precision(10);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
       "byte_order=\"LittleEndian\">\n<PolyData>\n"
    << "<Piece NumberOfPoints=\"" << n << "\" NumberOfLines=\"" << lines.size() << "\">\n";
  o << "<Points>\n";
  data_array(o, "position", 3, n, [&](std::size_t i, int c) {
    return c == 0 ? s.x[i] : c == 1 ? s.y[i] : 0.0;
  });
  o << "</Points>\n<PointData Scalars=\"radius\" Vectors=\"displacement\">\n";
  data_array(o, "radius", 1, n, [&](std::size_t i, int) { return s.r[i]; });
  data_array(o, "displacement", 3, n, [&](std::size_t i, int c) {
    return c == 0 ? s.x[i] - s.x0[i] : c == 1 ? s.y[i] - s.y0[i] : 0.0;
  });
  data_array(o, "velocity", 3, n, [&](std::size_t i, int c) {
    return c == 0 ? s.full_vx(i) : c == 1 ? s.full_vy(i) : 0.0;
  });
  if (s.has_rotation())
    data_array(o, "rotation", 1, n, [&](std::size_t i, int) { return s.theta[i]; });
  if (options.strain && s.has_strain()) {
    data_array(o, "strain", 3, n, [&](std::size_t i, int c) {
      return c == 2 ? 0.5 * s.strain[3 * i + 2] : s.strain[3 * i + c];  // tensor xy = gamma / 2
    });
    data_array(o, "stress", 3, n, [&](std::size_t i, int c) {
      // tau sums r sym(n (x) f_i): compression negative already (f_i = -F_n n).
      return s.tau[3 * i + c] / s.particle_area(i);
    });
  }
  data_array(o, "fixed", 1, n, [&](std::size_t i, int) { return double(s.fixed[i]); });
  data_array(o, "id", 1, n, [&](std::size_t i, int) { return double(i); });
  o << "</PointData>\n";
  if (!lines.empty()) {
    std::vector<BondResponse> resp;
    resp.reserve(lines.size());
    for (const auto b : lines) resp.push_back(s.evaluate_bond(b));
    o << "<CellData Scalars=\"normal_force\">\n";
    data_array(o, "normal_force", 1, lines.size(),
               [&](std::size_t k, int) { return s.kn * resp[k].h; });
    data_array(o, "tangential_force", 1, lines.size(),
               [&](std::size_t k, int) { return s.kt * resp[k].ut; });
    o << "</CellData>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (const auto b : lines) o << s.bi[b] << " " << s.bj[b] << "\n";
    o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < lines.size(); ++k) o << 2 * (k + 1) << "\n";
    o << "</DataArray>\n</Lines>\n";
  }
  o << "</Piece>\n</PolyData>\n</VTKFile>\n";
  return o.str();
}

std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries) {
  std::ostringstream o;
  o.precision(10);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
  for (const auto& [t, file] : entries)
    o << "<DataSet timestep=\"" << t << "\" file=\"" << file << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  return o.str();
}

}  // namespace ddem
