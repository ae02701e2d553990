// RIB displacement: the Displacement shaders and their parameters, the height map read from
// OpenEXR (and its errors, at file:line:column), displacementbound in its coordinate systems,
// and what each primitive gets (the transform's scale, its (s, t) range).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "height_map_fixture.h"
#include "reyes/io/image_io.h"
#include "rib_test_helpers.h"
#include "scratch_dir.h"

namespace {

using namespace rib_test;
using reyes::Displacement;
using reyes::DisplacementType;

const Displacement& displacement_of(const Scene& s, size_t prim) {
  EXPECT_GE(s.primitives[prim].displacement, 0);
  return s.displacements[size_t(s.primitives[prim].displacement)];
}

TEST(RibDisplacement, BumpsWithParametersAndDefaults) {
  Scene s = parse(kWorld +
                  "AttributeBegin\nDisplacement \"bumps\" \"amplitude\" [0.2] \"frequency\" [3]\n" +
                  kUnitBilinear + "Displacement \"bumps\"\n" + kUnitBilinear + "AttributeEnd\n" +
                  kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 3u);
  const Displacement& a = displacement_of(s, 0);
  EXPECT_EQ(a.type, DisplacementType::kBumps);
  EXPECT_FLOAT_EQ(a.amplitude, 0.2f);
  EXPECT_FLOAT_EQ(a.frequency, 3);
  EXPECT_FLOAT_EQ(a.to_camera, 1);
  EXPECT_FLOAT_EQ(a.bound, 0) << "no displacementbound given";
  const Displacement& b = displacement_of(s, 1);
  EXPECT_FLOAT_EQ(b.amplitude, 0.1f);
  EXPECT_FLOAT_EQ(b.frequency, 4);
  EXPECT_EQ(s.primitives[2].displacement, -1) << "AttributeEnd restores no displacement";
  EXPECT_TRUE(s.warnings.empty());
}

TEST(RibDisplacement, NullAndUnknownShaders) {
  Scene s = parse(kWorld + "Displacement \"bumps\"\nDisplacement \"null\"\n" + kUnitBilinear +
                  "Displacement \"wrinkles\" \"Km\" [1]\n" + kUnitBilinear + "WorldEnd\n");
  EXPECT_EQ(s.primitives[0].displacement, -1);
  EXPECT_EQ(s.primitives[1].displacement, -1);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_TRUE(contains(s.warnings[0],
                       "test.rib:5:1: warning: unknown displacement 'wrinkles': "
                       "not displaced"))
      << s.warnings[0];
  Scene w = parse(kWorld + "Displacement \"bumps\" \"Km\" [1]\n" + kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_TRUE(contains(w.warnings[0], "unknown parameter \"Km\"")) << w.warnings[0];
}

TEST(RibDisplacement, BoundAndAmountsFollowTheirCoordinateSystems) {
  Scene s =
      parse("Scale 2 2 2\n" + kWorld +  // world -> camera scales by 2
            "AttributeBegin\nScale 3 3 3\nDisplacement \"bumps\"\n"
            "Attribute \"displacementbound\" \"sphere\" [0.5]\n" +  // object: x 6
            kUnitBilinear +
            "Attribute \"displacementbound\" \"sphere\" [0.5] \"coordinatesystem\" [\"world\"]\n" +
            kUnitBilinear +
            "Attribute \"displacementbound\" \"sphere\" [0.5] \"coordinatesystem\" [\"camera\"]\n" +
            kUnitBilinear + "Scale 5 5 5\n" +
            "Attribute \"displacementbound\" \"sphere\" [0.5] \"coordinatesystem\" [\"object\"]\n" +
            kUnitBilinear + "AttributeEnd\nWorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 4u);
  EXPECT_NEAR(displacement_of(s, 0).bound, 3.0f, 1e-5f);
  EXPECT_NEAR(displacement_of(s, 0).to_camera, 6.0f, 1e-5f) << "amounts in shader space";
  EXPECT_NEAR(displacement_of(s, 1).bound, 1.0f, 1e-5f);
  EXPECT_NEAR(displacement_of(s, 2).bound, 0.5f, 1e-6f);
  EXPECT_NEAR(displacement_of(s, 3).bound, 15.0f, 1e-4f) << "the primitive's own object space";
  EXPECT_NEAR(displacement_of(s, 3).to_camera, 6.0f, 1e-5f)
      << "shader space is fixed where Displacement was declared";
}

TEST(RibDisplacement, NonUniformScaleBoundsTheLargestStretch) {
  Scene s = parse(kWorld +
                  "Scale 1 4 2\nDisplacement \"bumps\"\n"
                  "Attribute \"displacementbound\" \"sphere\" [0.25]\n" +
                  kUnitBilinear + "WorldEnd\n");
  EXPECT_NEAR(displacement_of(s, 0).bound, 1.0f, 1e-5f);      // 0.25 x 4
  EXPECT_NEAR(displacement_of(s, 0).to_camera, 2.0f, 1e-5f);  // cube root of 8
}

TEST(RibDisplacement, PatchMeshCellsKeepTheirTextureRange) {
  Scene s = parse(kWorld +
                  "Displacement \"bumps\"\n"
                  "PatchMesh \"bilinear\" 3 \"nonperiodic\" 2 \"nonperiodic\" \"P\" "
                  "[0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0]\nWorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 2u);
  EXPECT_FLOAT_EQ(displacement_of(s, 1).s_range[0], s.primitives[1].u_range[0]);
  EXPECT_FLOAT_EQ(displacement_of(s, 1).s_range[1], s.primitives[1].u_range[1]);
  EXPECT_FLOAT_EQ(displacement_of(s, 1).t_range[1], s.primitives[1].v_range[1]);
}

TEST(RibDisplacement, BadBoundsAreErrorsAtTheirParameter) {
  expect_error(kWorld + "Attribute \"displacementbound\" \"sphere\" [-1]\n", 2, 31,
               "displacementbound \"sphere\" must be a finite radius >= 0");
  expect_error(
      kWorld + "Attribute \"displacementbound\" \"sphere\" [1] \"coordinatesystem\" [\"lens\"]\n",
      2, 44, "unknown displacementbound coordinate system 'lens'");
  // A named CoordinateSystem is a valid space.
  Scene s = parse(kWorld +
                  "TransformBegin\nScale 2 2 2\nCoordinateSystem \"big\"\nTransformEnd\n"
                  "Displacement \"bumps\"\nAttribute \"displacementbound\" \"sphere\" [1] "
                  "\"coordinatesystem\" [\"big\"]\n" +
                  kUnitBilinear + "WorldEnd\n");
  EXPECT_NEAR(displacement_of(s, 0).bound, 2.0f, 1e-5f);
}

TEST(RibDisplacement, HeightMapIsReadRelativeToTheRibFile) {
  reyes::test::ScratchDir dir;
  reyes::Image img(3, 2, {"Y"});
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) img.at(i, j, 0) = float(i + 10 * j);
  reyes::write_exr((dir.path() / "h.exr").string(), img);
  const std::string rib = (dir.path() / "scene.rib").string();
  std::ofstream(rib) << kWorld
                     << "Displacement \"heightmap\" \"texturename\" \"h.exr\" \"Km\" [2]\n"
                     << kUnitBilinear << kUnitBilinear << "WorldEnd\n";
  Scene s = reyes::parse_rib_file(rib);
  ASSERT_EQ(s.height_maps.size(), 1u);
  EXPECT_EQ(s.height_maps[0].width, 3);
  EXPECT_EQ(s.height_maps[0].height, 2);
  ASSERT_EQ(s.texels.size(), 6u);
  EXPECT_EQ(s.texels[4], 11.0f);  // texel (1, 1)
  const Displacement& d = displacement_of(s, 1);
  EXPECT_EQ(d.type, DisplacementType::kHeightMap);
  EXPECT_FLOAT_EQ(d.Km, 2);
  EXPECT_EQ(d.map_width, 3);
  EXPECT_EQ(d.map_offset, 0u);
}

TEST(RibDisplacement, HeightMapErrors) {
  expect_error(kWorld + "Displacement \"heightmap\" \"texturename\" \"missing.exr\"\n", 2, 26,
               "cannot read height map 'missing.exr'");
  expect_error(kWorld + "Displacement \"heightmap\" \"Km\" [1]\n", 2, 1,
               "Displacement \"heightmap\" needs \"texturename\"");
  reyes::test::ScratchDir dir;
  reyes::Image img(2, 2, {"R", "G", "B"});
  img.at(1, 0, 0) = std::nanf("");
  reyes::write_exr((dir.path() / "nan.exr").string(), img);
  const std::string rib = (dir.path() / "scene.rib").string();
  std::ofstream(rib) << kWorld << "Displacement \"heightmap\" \"texturename\" \"nan.exr\"\n";
  try {
    reyes::parse_rib_file(rib);
    ADD_FAILURE() << "a NaN texel was accepted";
  } catch (const RibError& e) {
    EXPECT_TRUE(contains(e.what(), "non-finite texel at (1, 0)")) << e.what();
  }
}

TEST(RibDisplacement, CommittedHeightMapMatchesItsFormula) {
  // fixtures/plateau_height.exr is written by tests/tools/make_height_map.cpp.
  const reyes::Image img = reyes::read_exr(fixture("plateau_height.exr"));
  ASSERT_EQ(img.width, reyes::test::kPlateauMapSize);
  ASSERT_EQ(img.height, reyes::test::kPlateauMapSize);
  for (int j = 0; j < img.height; ++j)
    for (int i = 0; i < img.width; ++i)
      ASSERT_EQ(img.at(i, j, 0), reyes::test::plateau_texel(i, j)) << i << "," << j;
}

}  // namespace
