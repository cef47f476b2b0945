// Edge names (the one enum <-> string table) and the edge selection rule.
#include <catch2/catch.hpp>

#include "sample/edges.hpp"

namespace ddem {

TEST_CASE("edge names round trip and unknown names are rejected", "[edges]") {
  const auto names = edge_names();
  REQUIRE(names.size() == 4);
  CHECK(names[0] == "left");
  CHECK(names[1] == "right");
  CHECK(names[2] == "bottom");
  CHECK(names[3] == "top");
  for (Edge e : {Edge::left, Edge::right, Edge::bottom, Edge::top}) {
    const auto back = parse_edge(edge_name(e));
    REQUIRE(back.has_value());
    CHECK(*back == e);
  }
  CHECK_FALSE(parse_edge("Right").has_value());
  CHECK_FALSE(parse_edge("").has_value());
  CHECK_FALSE(parse_edge("rigth").has_value());
}

TEST_CASE("particles_at_edge uses x +- r against the box with a tolerance", "[edges]") {
  Sample s;
  s.box = Box{0, 10, 0, 4, false, true};
  s.x = {1.0, 5.0, 8.95, 9.0};
  s.y = {2.0, 0.5, 2.0, 3.8};
  s.r = {1.0, 0.5, 1.0, 0.5};
  // disc 0 touches the left wall (x - r = 0); disc 2 ends 0.05 short of the right one.
  CHECK(particles_at_edge(s, Edge::left, 1e-9) == std::vector<std::int32_t>{0});
  CHECK(particles_at_edge(s, Edge::right, 1e-9).empty());
  CHECK(particles_at_edge(s, Edge::right, 0.1) == std::vector<std::int32_t>{2});
  CHECK(particles_at_edge(s, Edge::bottom, 1e-9) == std::vector<std::int32_t>{1});
  CHECK(particles_at_edge(s, Edge::top, 1e-9) == std::vector<std::int32_t>{3});
}

}  // namespace ddem
