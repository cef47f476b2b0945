#include "sample/edges.hpp"

namespace ddem {
namespace {

constexpr std::array<Edge, 4> kEdges = {Edge::left, Edge::right, Edge::bottom, Edge::top};

}  // namespace

std::string_view edge_name(Edge e) {
  switch (e) {
    case Edge::left:
      return "left";
    case Edge::right:
      return "right";
    case Edge::bottom:
      return "bottom";
    case Edge::top:
      return "top";
  }
  return "unknown";
}

std::optional<Edge> parse_edge(std::string_view name) {
  for (Edge e : kEdges)
    if (edge_name(e) == name) return e;
  return std::nullopt;
}

std::array<std::string_view, 4> edge_names() {
  std::array<std::string_view, 4> out;
  for (std::size_t k = 0; k < kEdges.size(); ++k) out[k] = edge_name(kEdges[k]);
  return out;
}

std::vector<std::int32_t> particles_at_edge(const Sample& s, Edge edge, double tolerance) {
  std::vector<std::int32_t> out;
  const Box& b = s.box;
  for (std::size_t i = 0; i < s.size(); ++i) {
    bool at = false;
    switch (edge) {
      case Edge::left:
        at = s.x[i] - s.r[i] < b.xlo + tolerance;
        break;
      case Edge::right:
        at = s.x[i] + s.r[i] > b.xhi - tolerance;
        break;
      case Edge::bottom:
        at = s.y[i] - s.r[i] < b.ylo + tolerance;
        break;
      case Edge::top:
        at = s.y[i] + s.r[i] > b.yhi - tolerance;
        break;
    }
    if (at) out.push_back(static_cast<std::int32_t>(i));
  }
  return out;
}

}  // namespace ddem
