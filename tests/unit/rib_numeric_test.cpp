// Non-finite input (docs/rib-subset.md, "Numbers"): every number must stay finite as a float,
// and what transforms and bases make of finite numbers must too; singular transforms are
// accepted and give degenerate geometry that renders without NaN.
#include <cmath>

#include "reyes/cpu/cpu_renderer.h"
#include "rib_test_helpers.h"

using namespace rib_test;

namespace {

const std::string kCamera = "Format 32 32 1\nProjection \"perspective\"\nTranslate 0 0 5\n";

std::string bicubic_with_last(const std::string& last) {
  std::string p = "Patch \"bicubic\" \"P\" [";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (r < 3 || c < 3) p += std::to_string(c) + " " + std::to_string(r) + " 0 ";
  return p + "3 3 " + last + "]\n";
}

TEST(RibNumbers, OverflowingAFloatIsAnErrorAtTheNumber) {
  // The case that rendered an empty image with exit 0: 1e39 is a finite double.
  const std::string patch = bicubic_with_last("1e39");
  expect_error(kWorld + patch, 2, int(patch.find("1e39")) + 1,
               "Patch: number 1e39 is out of range for a float");
  expect_error("Translate 0 0 -3.5e38\n", 1, 15, "out of range for a float");
  expect_error("Color [1 4e38 1]\n", 1, 10, "out of range for a float");
  // The largest float is fine, and so are tiny numbers (they round to 0 or a denormal).
  EXPECT_NO_THROW(parse("Translate 0 0 3.4e38\nTranslate 1e-50 0 0\n"));
}

TEST(RibNumbers, TransformsThatOverflowAreErrorsAtThePatch) {
  // Each number is a fine float; the camera-space control points are not.
  expect_error(kWorld + "Scale 1e30 1e30 1e30\nScale 1e20 1 1\n" + kUnitBilinear, 4, 1,
               "not finite as a float in camera space");
  // Overflow in double gives inf and inf - inf = NaN: the same error, not a NaN patch.
  std::string scales;
  for (int i = 0; i < 9; ++i) scales += "Scale 3e38 1 1\n";  // 3e38^9 overflows a double
  expect_error(kWorld + scales + kUnitBilinear, 11, 1, "not finite as a float");
  // A projective transform that sends a control point to w = 0.
  expect_error(kWorld + "ConcatTransform [1 0 0 0  0 1 0 0  0 0 1 -1  0 0 0 1]\n" +
                   "Patch \"bilinear\" \"P\" [0 0 1  1 0 0  0 1 0  1 1 0]\n",
               3, 1, "not finite as a float");
}

TEST(RibNumbers, AHugeBasisIsAnErrorNotANaNPatch) {
  std::string basis = "Basis [";
  for (int i = 0; i < 16; ++i) basis += i % 5 == 0 ? "3e38 " : "1 ";
  basis += "] 3 \"bezier\" 3\n";
  const std::string patch = bicubic_with_last("3");
  expect_error(kWorld + basis + "Scale 1e10 1e10 1e10\n" + patch, 4, 1, "not finite as a float");
}

TEST(RibNumbers, LightsThatOverflowAreErrors) {
  expect_error(
      kWorld + "LightSource \"pointlight\" 1 \"intensity\" 1e30 \"lightcolor\" [1e30 1 1]\n", 2, 1,
      "not finite as a float");
}

TEST(RibNumbers, SingularTransformsGiveDegenerateGeometryThatRendersFinite) {
  // Scale 1 1 0 flattens (a flat patch stays whole); Scale 0 0 0 collapses it to a point.
  // Both are accepted (a singular CTM is legal RenderMan) and render with no NaN or Inf.
  for (const char* scale : {"Scale 1 1 0", "Scale 0 0 0", "Scale 1 0 1"}) {
    const Scene s = parse(kCamera + kWorld + "Surface \"constant\"\n" + scale + "\n" +
                          "Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]\nWorldEnd\n");
    ASSERT_EQ(s.primitives.size(), 1u) << scale;
    const reyes::FrameOutput out = reyes::render_cpu(s, reyes::RenderSettings{});
    double alpha = 0;
    for (float v : out.image.data) {
      ASSERT_FALSE(std::isnan(v)) << scale;
      ASSERT_FALSE(std::isinf(v) && v != 3.40282347e38f) << scale;
    }
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) alpha += out.image.at(x, y, 3);
    if (std::string(scale) == "Scale 1 1 0")
      EXPECT_GT(alpha, 20) << "a flattened flat patch is still visible (6.4 x 6.4 px)";
    else
      EXPECT_LT(alpha, 1e-6) << scale << ": zero-area geometry covers nothing";
  }
}

}  // namespace
