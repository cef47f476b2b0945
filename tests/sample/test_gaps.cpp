// Gaps of bonded and unbonded pairs (sample/gaps.hpp).
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "fixtures.hpp"
#include "sample/gaps.hpp"

namespace ddem {
namespace {

TEST_CASE("bond gaps: bonded touching pairs, nearest unbonded neighbours") {
  const Sample s = test::hex_cell(4, HexPeriodicity::xy);
  const BondGaps g = bond_gaps(s);
  CHECK(std::abs(g.max_bonded) < 1e-15);
  CHECK(test::close(g.min_unbonded, 2 * (std::sqrt(3.0) - 1) * 1e-4, 1e-9));
}

}  // namespace
}  // namespace ddem
