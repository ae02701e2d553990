// RIB motion and lens: Shutter, MotionBegin/MotionEnd around transforms (object and camera) and
// around geometry, DepthOfField; the camera-space control points at each key checked against
// points transformed by hand; every malformed motion block an error naming file:line:column.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "reyes/frame/frame_setup.h"
#include "rib_test_helpers.h"

namespace {

using namespace rib_test;

Scene parse_world(const std::string& text) {
  return parse(text + "WorldEnd\n");
}

// The bilinear unit square's corner (0, 0, 0) is control point 0, (1, 1, 0) control point 15.
TEST(RibMotion, TranslateInsideAMotionBlockMovesThePrimitive) {
  const Scene s = parse_world("Shutter 0 1\n" + kWorld +
                              "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 2 0 5\nMotionEnd\n" +
                              kUnitBilinear);
  ASSERT_EQ(s.primitives.size(), 1u);
  const Primitive& p = s.primitives[0];
  ASSERT_EQ(p.motion_times, (std::vector<double>{0, 1}));
  ASSERT_EQ(p.motion_patches.size(), 2u);
  expect_near(p.motion_patches[0].p[0], Vec3<double>(0, 0, 5));
  expect_near(p.motion_patches[1].p[0], Vec3<double>(2, 0, 5));
  expect_near(p.motion_patches[1].p[15], Vec3<double>(3, 1, 5));
  expect_near(p.patch.p[0], Vec3<double>(0, 0, 5));  // the first key
  EXPECT_DOUBLE_EQ(s.options.shutter_open, 0);
  EXPECT_DOUBLE_EQ(s.options.shutter_close, 1);
}

TEST(RibMotion, StaticTransformsAfterAMotionBlockApplyToEveryKey) {
  const Scene s = parse_world(kWorld +
                              "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\nMotionEnd\n"
                              "Scale 2 2 2\nTranslate 0 0 3\n" +
                              kUnitBilinear);
  const Primitive& p = s.primitives[0];
  // p' = T_key * S * T(0,0,3) * p: (0,0,0) -> (0,0,6) then + key translation.
  expect_near(p.motion_patches[0].p[0], Vec3<double>(0, 0, 6));
  expect_near(p.motion_patches[1].p[0], Vec3<double>(1, 0, 6));
  expect_near(p.motion_patches[1].p[15], Vec3<double>(3, 2, 6));
}

TEST(RibMotion, RotationKeysAndFourKeysInterpolateInBetween) {
  const Scene s = parse_world(kWorld +
                              "Translate 0 0 10\n"
                              "MotionBegin [0 0.25 0.5 1]\nRotate 0 0 0 1\nRotate 30 0 0 1\n"
                              "Rotate 60 0 0 1\nRotate 90 0 0 1\nMotionEnd\n" +
                              kUnitBilinear);
  const Primitive& p = s.primitives[0];
  ASSERT_EQ(p.motion_patches.size(), 4u);
  // Corner (1, 0, 0) (control point 3) rotated by 30 degrees about z.
  const double c = std::cos(M_PI / 6), sn = std::sin(M_PI / 6);
  expect_near(p.motion_patches[1].p[3], Vec3<double>(c, sn, 10), 1e-12);
  expect_near(p.motion_patches[3].p[3], Vec3<double>(0, 1, 10), 1e-12);
}

TEST(RibMotion, CameraMotionBeforeWorldBeginMovesEverything) {
  const Scene s = parse_world(
      "Shutter 0 1\nMotionBegin [0 1]\nTranslate 0 0 5\nTranslate 0 0 7\n"
      "MotionEnd\n" +
      kWorld + kUnitBilinear);
  const Primitive& p = s.primitives[0];
  ASSERT_EQ(p.motion_times, (std::vector<double>{0, 1}));
  expect_near(p.motion_patches[0].p[0], Vec3<double>(0, 0, 5));
  expect_near(p.motion_patches[1].p[0], Vec3<double>(0, 0, 7));
}

TEST(RibMotion, CameraAndObjectKeysAtDifferentTimesUnite) {
  const Scene s = parse_world(
      "MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 0 0 7\nMotionEnd\n" + kWorld +
      "MotionBegin [0 0.5]\nTranslate 0 0 0\nTranslate 4 0 0\nMotionEnd\n" + kUnitBilinear);
  const Primitive& p = s.primitives[0];
  ASSERT_EQ(p.motion_times, (std::vector<double>{0, 0.5, 1}));
  // At 0.5 the camera is half way (z 6) and the object at its second key (x 4).
  expect_near(p.motion_patches[1].p[0], Vec3<double>(4, 0, 6));
  // Past its last key the object stays there; the camera goes on.
  expect_near(p.motion_patches[2].p[0], Vec3<double>(4, 0, 7));
}

TEST(RibMotion, MovingPatchGeometry) {
  const Scene s = parse_world(kWorld +
                              "MotionBegin [0 1]\n"
                              "Patch \"bilinear\" \"P\" [0 0 1  1 0 1  0 1 1  1 1 1]\n"
                              "Patch \"bilinear\" \"P\" [0 0 3  1 0 3  0 1 3  1 1 3]\n"
                              "MotionEnd\n");
  ASSERT_EQ(s.primitives.size(), 1u);
  const Primitive& p = s.primitives[0];
  expect_near(p.motion_patches[0].p[15], Vec3<double>(1, 1, 1));
  expect_near(p.motion_patches[1].p[15], Vec3<double>(1, 1, 3));
}

TEST(RibMotion, MalformedMotionBlocksAreErrors) {
  expect_error(kWorld + "MotionBegin [0 1]\nTranslate 0 0 1\nMotionEnd\n", 4, 1,
               "holds 1 request(s); expected 2");
  expect_error(kWorld + "MotionBegin [0 1]\nTranslate 0 0 1\nRotate 3 0 0 1\nMotionEnd\n", 4, 1,
               "mismatched requests");
  expect_error(kWorld + "MotionBegin [0 1]\nTranslate 0 0 1\nTranslate 0 0 2\nTranslate 0 0 3\n", 5,
               1, "too many requests");
  expect_error(kWorld + "MotionBegin [0 1]\nSurface \"matte\"\n", 3, 1,
               "not allowed inside MotionBegin");
  expect_error(kWorld + "MotionBegin [1 0]\n", 2, 1, "must increase");
  expect_error(kWorld + "MotionBegin [0]\n", 2, 1, "at least two times");
  expect_error(kWorld + "MotionBegin [0 1 2 3 4]\n", 2, 1, "at most 4 motion keys");
  expect_error(kWorld + "MotionBegin [0 1]\nMotionBegin [0 1]\n", 3, 1,
               "not allowed inside MotionBegin");
  expect_error(kWorld + "MotionEnd\n", 2, 1, "without MotionBegin");
  expect_error(kWorld + "MotionBegin [0 1]\nTranslate 0 0 1\n", 2, 1, "never closed");
  expect_error(kWorld +
                   "MotionBegin [0 1]\n"
                   "PatchMesh \"bilinear\" 2 \"nonperiodic\" 2 \"nonperiodic\" \"P\" "
                   "[0 0 1 1 0 1 0 1 1 1 1 1]\n"
                   "PatchMesh \"bilinear\" 3 \"nonperiodic\" 2 \"nonperiodic\" \"P\" "
                   "[0 0 1 1 0 1 2 0 1 0 1 1 1 1 1 2 1 1]\n"
                   "MotionEnd\n",
               5, 1, "differ in their patch count");
  // A transform that already moves can only be moved again at the same times.
  expect_error(kWorld +
                   "MotionBegin [0 1]\nTranslate 0 0 1\nTranslate 0 0 2\nMotionEnd\n"
                   "MotionBegin [0 0.5]\nTranslate 0 0 1\nTranslate 0 0 2\nMotionEnd\n",
               7, 1, "must share their times");
  expect_error("Shutter 1 0\n", 1, 1, "closes before it opens");
}

TEST(RibMotion, DepthOfFieldSetsTheThinLens) {
  Scene s =
      parse_world("Projection \"perspective\" \"fov\" [40]\nDepthOfField 2 0.5 12\n" + kWorld);
  EXPECT_DOUBLE_EQ(s.options.camera.lens_radius, 0.5 / (2 * 2));
  EXPECT_DOUBLE_EQ(s.options.camera.focal_distance, 12);
  // No arguments: a pinhole again; RI_INFINITY and beyond: a pinhole.
  s = parse_world("Projection \"perspective\"\nDepthOfField 2 0.5 12\nDepthOfField\n" + kWorld);
  EXPECT_EQ(s.options.camera.lens_radius, 0);
  s = parse_world("Projection \"perspective\"\nDepthOfField 1e38 0.5 12\n" + kWorld);
  EXPECT_EQ(s.options.camera.lens_radius, 0);
  expect_error("DepthOfField 0 0.5 12\n", 1, 1, "f-stop must be positive");
  expect_error("DepthOfField 2 0.5 -1\n", 1, 1, "focal distance must be positive");
  expect_error("Projection \"orthographic\"\nDepthOfField 2 0.5 12\nWorldBegin\n", 3, 1,
               "needs Projection \"perspective\"");
}

TEST(RibMotion, FrameMotionKeysLieInsideTheShutter) {
  // Keys at 0, 0.5 and 1; shutter [0.25, 0.75]: keys 0.25, 0.5, 0.75, normalized 0, 0.5, 1.
  const Scene s = parse_world("Shutter 0.25 0.75\n" + kWorld +
                              "MotionBegin [0 0.5 1]\nTranslate 0 0 1\nTranslate 2 0 1\n"
                              "Translate 0 0 1\nMotionEnd\n" +
                              kUnitBilinear);
  const reyes::FrameMotion f = reyes::frame_motion(s);
  ASSERT_EQ(f.keys.count, 3);
  EXPECT_EQ(f.slots(), 4);
  EXPECT_FLOAT_EQ(f.keys.time[0], 0.0f);
  EXPECT_FLOAT_EQ(f.keys.time[1], 0.5f);
  EXPECT_FLOAT_EQ(f.keys.time[2], 1.0f);
  const std::vector<BezierPatch<double>> keys = reyes::primitive_keys(s, f, 0);
  expect_near(keys[0].p[0], Vec3<double>(1, 0, 1));  // x at t = 0.25: half way to 2
  expect_near(keys[1].p[0], Vec3<double>(2, 0, 1));
  expect_near(keys[2].p[0], Vec3<double>(1, 0, 1));
  expect_near(keys[3].p[0], keys[2].p[0]);  // the padding slot repeats the last key
  EXPECT_TRUE(f.sampled_3d());
}

TEST(RibMotion, ZeroLengthShutterOrNoMotionIsStatic) {
  const std::string moving =
      kWorld + "MotionBegin [0 1]\nTranslate 0 0 1\nTranslate 2 0 1\nMotionEnd\n" + kUnitBilinear;
  const reyes::FrameMotion none = reyes::frame_motion(parse_world(moving));  // default Shutter 0 0
  EXPECT_EQ(none.keys.count, 1);
  EXPECT_FALSE(none.sampled_3d());
  const Scene half = parse_world("Shutter 0.5 0.5\n" + moving);
  const reyes::FrameMotion f = reyes::frame_motion(half);
  EXPECT_EQ(f.keys.count, 1);
  expect_near(reyes::primitive_keys(half, f, 0)[0].p[0], Vec3<double>(1, 0, 1));
  EXPECT_FALSE(
      reyes::frame_motion(parse_world("Shutter 0 1\n" + kWorld + kUnitBilinear)).sampled_3d());
}

}  // namespace
