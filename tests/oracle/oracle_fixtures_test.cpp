// The oracle over every fixture: zero gated mismatches (outside the edge band, or fill-rule
// violations inside it). Small overrides keep the suite fast: 256x256 at 4 spp (the teapot
// too), documented in docs/verification.md.
#include <gtest/gtest.h>

#include <string>

#include "fixture_render.h"
#include "reyes/compare/oracle.h"

namespace reyes {
namespace {

class OracleFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(OracleFixture, NoGatedMismatches) {
  const FrameOutput f = test::render_fixture(GetParam(), "256x256", 4);
  const OracleResult r = run_oracle(f.stages);
  SCOPED_TRACE(oracle_summary(r));
  ASSERT_TRUE(r.applicable);
  EXPECT_EQ(r.samples, 256u * 256u * 4u);
  EXPECT_GT(r.triangles, 0u);
  // Something is drawn and the oracle agrees on it.
  EXPECT_GT(f.stats.samples_covered, 0u);
  EXPECT_GT(r.count[0], r.samples / 2);
  EXPECT_EQ(r.gated_mismatches(), 0u);
  EXPECT_EQ(r.illegal_winners, 0u);
  // The edge band is a sliver, not a blanket: under 0.5% of samples.
  uint64_t band = 0;
  for (uint64_t b : r.edge_band) band += b;
  EXPECT_LT(band, r.samples / 200);
}

INSTANTIATE_TEST_SUITE_P(Fixtures, OracleFixture,
                         ::testing::Values("flat_patch", "shared_edge", "sphere", "eye_split",
                                           "bspline_mesh", "teapot", "displaced_sphere",
                                           "heightmap_plane", "displaced_teapot", "torus",
                                           "quadric_sphere", "quadrics", "nurbs_torus",
                                           "polygon_mesh", "primitives", "mb_primitives",
                                           "subdiv_cube", "subdiv_shapes", "primitive_variables"));

TEST(OracleDouble, TeapotDoublePrecisionDump) {
  const FrameOutput f = test::render_fixture("teapot", "128x128", 4, 0, "double");
  const OracleResult r = run_oracle(f.stages);
  SCOPED_TRACE(oracle_summary(r));
  EXPECT_EQ(r.gated_mismatches(), 0u);
  EXPECT_EQ(r.illegal_winners, 0u);
}

}  // namespace
}  // namespace reyes
