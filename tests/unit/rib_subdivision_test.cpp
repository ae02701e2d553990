// The SubdivisionMesh request: its arguments, tags and attributes, the errors it reports at
// file:line:column, and what it warns and counts (the conversion itself: subdivision_test.cpp).
#include <gtest/gtest.h>

#include <string>

#include "rib_test_helpers.h"
#include "subdivision_meshes.h"

namespace {

using namespace rib_test;

const std::string kCubeFaces =
    "[4 4 4 4 4 4] [0 2 3 1  4 5 7 6  0 1 5 4  2 6 7 3  0 4 6 2  1 3 7 5]";
const std::string kCubeP =
    "\"P\" [-1 -1 -1  1 -1 -1  -1 1 -1  1 1 -1  -1 -1 1  1 -1 1  -1 1 1  1 1 1]";

std::string cube(const std::string& tags = "", const std::string& before = "") {
  return kWorld + before + "SubdivisionMesh \"catmull-clark\" " + kCubeFaces + " " + tags + " " +
         kCubeP + "\nWorldEnd\n";
}

TEST(RibSubdivision, ACubeBecomesPatchesAtTheLevelItsFitNeeds) {
  const Scene s = parse(cube());
  const auto r = reyes::rib::subdivision_patches(subdiv_test::cube());
  EXPECT_EQ(s.primitives.size(), r.patches.size());
  EXPECT_EQ(s.subdivision.meshes, 1u);
  EXPECT_EQ(s.subdivision.patches, r.patches.size());
  EXPECT_EQ(s.subdivision.exact + s.subdivision.fitted, r.patches.size());
  EXPECT_EQ(s.subdivision.max_level, r.level);
  EXPECT_LE(s.subdivision.worst_fit_relative, reyes::rib::kSubdivisionTolerance);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(RibSubdivision, TheLevelAndToleranceAttributesAreHonoured) {
  EXPECT_EQ(parse(cube("", "Attribute \"subdivision\" \"level\" [1]\n")).primitives.size(), 24u);
  EXPECT_EQ(parse(cube("", "Attribute \"subdivision\" \"level\" [0]\n")).primitives.size(), 6u);
  // A looser tolerance is met at a lower level.
  const size_t fine = parse(cube()).primitives.size();
  const size_t loose =
      parse(cube("", "Attribute \"subdivision\" \"tolerance\" [0.01]\n")).primitives.size();
  EXPECT_LT(loose, fine);
  // Attributes are scoped.
  const Scene s =
      parse(kWorld + "AttributeBegin\nAttribute \"subdivision\" \"level\" [1]\nAttributeEnd\n" +
            "SubdivisionMesh \"catmull-clark\" " + kCubeFaces + " " + kCubeP + "\nWorldEnd\n");
  EXPECT_EQ(s.primitives.size(), fine);
}

TEST(RibSubdivision, TagsWithTwoOrThreeCountsEach) {
  // A crease with 2 counts per tag, and creasemethod, which needs a string (3 counts per tag).
  const Scene two = parse(cube("[\"crease\"] [2 1] [0 1] [3]"));
  const Scene three =
      parse(cube("[\"crease\" \"creasemethod\"] [2 1 0  0 0 1] [0 1] [3] [\"chaikin\"]"));
  EXPECT_FALSE(two.primitives.empty());
  EXPECT_FALSE(three.primitives.empty());
  EXPECT_TRUE(two.warnings.empty());
  EXPECT_TRUE(three.warnings.empty());
  // The crease changes the surface: not the smooth cube's patches.
  const Scene smooth = parse(cube());
  ASSERT_FALSE(smooth.primitives.empty());
  EXPECT_FALSE(two.primitives.size() == smooth.primitives.size() &&
               two.primitives[0].patch.at(0, 0) == smooth.primitives[0].patch.at(0, 0) &&
               two.primitives.back().patch.at(3, 3) == smooth.primitives.back().patch.at(3, 3));
}

TEST(RibSubdivision, ALevelBeyondThePatchLimitIsLoweredWithAWarning) {
  RibParseOptions options;
  options.max_subdivision_patches = 100;
  const Scene s = parse(cube("", "Attribute \"subdivision\" \"level\" [3]\n"), options);
  EXPECT_EQ(s.primitives.size(), 96u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_TRUE(contains(s.warnings[0], "level 3 would make 384 patches")) << s.warnings[0];
}

TEST(RibSubdivision, HolesRemoveTheirFaces) {
  const Scene s =
      parse(cube("[\"hole\"] [1 0] [2] []", "Attribute \"subdivision\" \"level\" [1]\n"));
  EXPECT_EQ(s.primitives.size(), 20u);  // 5 faces of 4
}

TEST(RibSubdivision, UnknownTagsAndSchemesAreWarnedAndCounted) {
  const Scene s = parse(cube("[\"smoothtriangles\"] [1 0] [1] []"));
  EXPECT_FALSE(s.primitives.empty());
  EXPECT_EQ(s.skipped.at("SubdivisionMesh tag \"smoothtriangles\""), 1u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_TRUE(contains(s.warnings[0], "unknown tag \"smoothtriangles\"")) << s.warnings[0];
  const Scene loop =
      parse(kWorld + "SubdivisionMesh \"loop\" [3] [0 1 2] \"P\" [0 0 0 1 0 0 0 1 0]\nWorldEnd\n");
  EXPECT_TRUE(loop.primitives.empty());
  EXPECT_EQ(loop.skipped.at("SubdivisionMesh"), 1u);
  ASSERT_FALSE(loop.warnings.empty());
  EXPECT_TRUE(contains(loop.warnings[0], "\"loop\" is not supported")) << loop.warnings[0];
}

TEST(RibSubdivision, NoLimitSurfaceWarns) {
  // One open quad without interpolateboundary: every face is on the boundary.
  const Scene s =
      parse(kWorld +
            "SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
            "WorldEnd\n");
  EXPECT_TRUE(s.primitives.empty());
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_TRUE(contains(s.warnings[0], "no limit surface")) << s.warnings[0];
  const Scene b =
      parse(kWorld +
            "SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"interpolateboundary\"] [0 0] "
            "[] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\nWorldEnd\n");
  EXPECT_EQ(b.primitives.size(), 1u);  // interpolated: a bilinear-like patch, exact
}

// Expects the error at the column where `at` begins on line 2 (the request's line).
void expect_error_at(const std::string& request, const std::string& at, const std::string& needle) {
  const size_t column = request.find(at);
  ASSERT_NE(column, std::string::npos) << at;
  expect_error(kWorld + request + "\nWorldEnd\n", 2, int(column) + 1, needle);
}

TEST(RibSubdivision, BadInputIsAnErrorAtItsArgument) {
  const std::string head = "SubdivisionMesh \"catmull-clark\" " + kCubeFaces + " ";
  expect_error_at(head + "[\"crease\"] [2 1 0 0] [0 1] [3] " + kCubeP, "[2 1 0 0]",
                  "2 counts per tag");
  expect_error_at(head + "[\"crease\"] [2 1] [0 9] [3] " + kCubeP, "[\"crease\"]",
                  "names vertex 9");
  expect_error_at(head + "[\"crease\"] [2 1] [0 1] [-3] " + kCubeP, "[\"crease\"]", "sharpness");
  expect_error_at(head + "[\"hole\"] [1 0] [6] [] " + kCubeP, "[\"hole\"]", "names face 6");
  expect_error_at(head + "[\"interpolateboundary\"] [1 0] [3] [] " + kCubeP, "[\"interp",
                  "expected 0, 1 or 2");
  expect_error_at(head + "[\"creasemethod\"] [0 0] [] [] " + kCubeP, "[\"creasemethod\"]",
                  "\"normal\" or \"chaikin\"");
  expect_error_at(head + "[\"crease\"] [2 1] [0 1] [3 4] " + kCubeP, "[2 1]", "nargs asks for");
  expect_error_at("SubdivisionMesh \"catmull-clark\" [4 2] [0 1 2 3 0 1] " + kCubeP, "[4 2]",
                  "at least 3");
  expect_error_at("SubdivisionMesh \"catmull-clark\" [4] [0 1 2 8] " + kCubeP, "[0 1 2 8]",
                  "out of range");
  expect_error_at("Attribute \"subdivision\" \"level\" [9]", "[9]", "-1 (automatic) to 8");
  expect_error_at("Attribute \"subdivision\" \"tolerance\" [0]", "[0]", "positive");
}

TEST(RibSubdivision, AMeshMovesInsideMotionBegin) {
  const std::string moved =
      "\"P\" [-1 -1 -1  1 -1 -1  -1 1 -1  1 1 -1  -1 -1 1  1 -1 1  -1 1 1  1 1 3]";
  const Scene s = parse(kWorld + "MotionBegin [0 1]\nSubdivisionMesh \"catmull-clark\" " +
                        kCubeFaces + " " + kCubeP + "\nSubdivisionMesh \"catmull-clark\" " +
                        kCubeFaces + " " + moved + "\nMotionEnd\nWorldEnd\n");
  ASSERT_FALSE(s.primitives.empty());
  for (const Primitive& prim : s.primitives) ASSERT_EQ(prim.motion_patches.size(), 2u);
  EXPECT_EQ(s.primitives.size(), parse(cube()).primitives.size());  // the first key's level
}

}  // namespace
