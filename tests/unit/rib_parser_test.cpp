// RIB parser: tokenizer, structure, options, transforms, basis conversion, errors and fixtures.
#include "reyes/scene/rib_parser.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "reyes/core/bezier.h"
#include "rib_test_helpers.h"
#include "scratch_dir.h"

using reyes::BezierPatch;
using reyes::Primitive;
using reyes::RibError;
using reyes::RibParseOptions;
using reyes::Scene;
using reyes::Vec3;

using namespace rib_test;

// --- the main scene and the fixtures ---------------------------------------------------------

TEST(RibParser, TeapotParses) {
  std::ostringstream warnings;
  RibParseOptions options;
  options.warnings = &warnings;
  Scene s = reyes::parse_rib_file(fixture("teapot.rib"), options);
  EXPECT_EQ(s.primitives.size(), 32u);
  EXPECT_TRUE(s.warnings.empty()) << warnings.str();
  EXPECT_EQ(warnings.str(), "");
  EXPECT_EQ(s.options.xres, 512);
  EXPECT_EQ(s.options.yres, 512);
  EXPECT_EQ(s.options.camera.xres, 512);
  EXPECT_EQ(s.options.camera.yres, 512);
  EXPECT_EQ(s.options.camera.projection, reyes::Projection::kPerspective);
  EXPECT_FLOAT_EQ(s.options.fov, 36);
  EXPECT_NEAR(s.options.camera.inv_tan_half_fov, 1 / std::tan(18 * 3.14159265358979323846 / 180),
              1e-12);
  EXPECT_EQ(s.options.camera.screen_left, -1);
  EXPECT_EQ(s.options.camera.screen_top, 1);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].type, reyes::LightType::kAmbient);
  EXPECT_FLOAT_EQ(s.lights[0].color[0], 0.1f);
  EXPECT_EQ(s.lights[1].type, reyes::LightType::kDistant);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].surface, reyes::SurfaceType::kDefault);
  EXPECT_EQ(s.materials[1].surface, reyes::SurfaceType::kPlastic);
  EXPECT_FLOAT_EQ(s.materials[1].Kd, 0.75f);
  EXPECT_FLOAT_EQ(s.materials[1].Ks, 0.25f);
  EXPECT_FLOAT_EQ(s.materials[1].Cs[1], 0.5f);
  for (const Primitive& p : s.primitives) {
    EXPECT_EQ(p.sides, 2);
    EXPECT_EQ(p.material, 1);
  }
  EXPECT_EQ(s.primitives[0].source_line, 16u);  // line 15 is "# rim"
  EXPECT_EQ(s.source_path, fixture("teapot.rib"));
  // The first control point (1.4, 0, 2.4) times the row-vector camera matrix of the file.
  const double* M = kTeapotCamera;
  double p[4] = {1.4, 0, 2.4, 1}, q[3];
  for (int j = 0; j < 3; ++j) q[j] = p[0] * M[j] + p[1] * M[4 + j] + p[2] * M[8 + j] + M[12 + j];
  expect_near(s.primitives[0].patch.p[0], Vec3<double>(q[0], q[1], q[2]));
  // Everything lies in front of the camera.
  for (const Primitive& prim : s.primitives)
    for (const auto& cp : prim.patch.p) EXPECT_GT(cp.z, 5);
}

TEST(RibParser, NewFixturesParseWithoutWarnings) {
  struct Expect {
    const char* file;
    size_t primitives;
  } fixtures[] = {{"flat_patch.rib", 1},
                  {"shared_edge.rib", 2},
                  {"sphere.rib", 8},
                  {"eye_split.rib", 1},
                  {"bspline_mesh.rib", 9}};
  for (const Expect& f : fixtures) {
    SCOPED_TRACE(f.file);
    Scene s = reyes::parse_rib_file(fixture(f.file));
    EXPECT_TRUE(s.warnings.empty()) << (s.warnings.empty() ? "" : s.warnings[0]);
    EXPECT_EQ(s.primitives.size(), f.primitives);
    EXPECT_EQ(s.options.xres, 256);
    EXPECT_EQ(s.options.yres, 256);
    EXPECT_EQ(s.options.pixel_samples_x, 4);
    EXPECT_EQ(s.options.pixel_samples_y, 4);
    // Each starts with a "##" header comment.
    std::ifstream in(fixture(f.file));
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first.rfind("## ", 0), 0u);
  }
}

TEST(RibParser, FlatPatchCoversItsDocumentedRectangle) {
  Scene s = reyes::parse_rib_file(fixture("flat_patch.rib"));
  ASSERT_EQ(s.primitives.size(), 1u);
  EXPECT_EQ(s.options.camera.projection, reyes::Projection::kOrthographic);
  EXPECT_EQ(s.options.filter.type, reyes::FilterType::kBox);
  const BezierPatch<double>& p = s.primitives[0].patch;
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& cp : p.p) {
    Vec3<double> r = reyes::project_to_raster(s.options.camera, cp);
    xmin = std::min(xmin, r.x), xmax = std::max(xmax, r.x);
    ymin = std::min(ymin, r.y), ymax = std::max(ymax, r.y);
  }
  EXPECT_EQ(xmin, 64);
  EXPECT_EQ(xmax, 192);
  EXPECT_EQ(ymin, 64);
  EXPECT_EQ(ymax, 192);
  // Facing the camera: dPdu x dPdv points to -z.
  auto smp = reyes::evaluate_patch(p, 0.5, 0.5);
  EXPECT_LT(reyes::cross(smp.dPdu, smp.dPdv).z, 0);
  EXPECT_EQ(s.materials[s.primitives[0].material].surface, reyes::SurfaceType::kConstant);
}

TEST(RibParser, SharedEdgeIsBitIdentical) {
  Scene s = reyes::parse_rib_file(fixture("shared_edge.rib"));
  ASSERT_EQ(s.primitives.size(), 2u);
  for (int row = 0; row < 4; ++row)
    EXPECT_TRUE(s.primitives[0].patch.at(row, 3) == s.primitives[1].patch.at(row, 0));
}

TEST(RibParser, SphereIsWatertightAndFacesOutwards) {
  Scene s = reyes::parse_rib_file(fixture("sphere.rib"));
  ASSERT_EQ(s.primitives.size(), 8u);
  // Every non-degenerate boundary curve appears in exactly two patches with identical points.
  auto edge = [](const BezierPatch<double>& p, int e, int i) {
    switch (e) {
      case 0:
        return p.at(0, i);
      case 1:
        return p.at(3, i);
      case 2:
        return p.at(i, 0);
      default:
        return p.at(i, 3);
    }
  };
  Vec3<double> centre(0, 0, 5);
  for (size_t a = 0; a < 8; ++a) {
    const BezierPatch<double>& pa = s.primitives[a].patch;
    for (int ea = 0; ea < 4; ++ea) {
      if (edge(pa, ea, 0) == edge(pa, ea, 3)) continue;  // collapsed pole edge
      int matches = 0;
      for (size_t b = 0; b < 8; ++b) {
        if (b == a) continue;
        for (int eb = 0; eb < 4; ++eb) {
          bool fwd = true, rev = true;
          for (int i = 0; i < 4; ++i) {
            fwd = fwd && edge(pa, ea, i) == edge(s.primitives[b].patch, eb, i);
            rev = rev && edge(pa, ea, i) == edge(s.primitives[b].patch, eb, 3 - i);
          }
          matches += fwd || rev;
        }
      }
      EXPECT_EQ(matches, 1) << "patch " << a << " edge " << ea;
    }
    auto smp = reyes::evaluate_patch(pa, 0.5, 0.5);
    Vec3<double> n = reyes::cross(smp.dPdu, smp.dPdv);
    EXPECT_GT(reyes::dot(n, smp.P - centre), 0) << "patch " << a;
    EXPECT_NEAR(reyes::length(smp.P - centre), 1, 1e-3);
    EXPECT_FALSE(s.primitives[a].flip_normal);
    EXPECT_EQ(s.primitives[a].sides, 1);
  }
}

TEST(RibParser, EyeSplitFixtureCrossesTheEyePlane) {
  Scene s = reyes::parse_rib_file(fixture("eye_split.rib"));
  ASSERT_EQ(s.primitives.size(), 1u);
  double zmin = 1e9, zmax = -1e9;
  for (const auto& cp : s.primitives[0].patch.p)
    zmin = std::min(zmin, cp.z), zmax = std::max(zmax, cp.z);
  EXPECT_LT(zmin, 0);
  EXPECT_GT(zmax, 0);
}

// --- tokenizer -------------------------------------------------------------------------------

TEST(RibParser, TokenizerNumbersStringsAndComments) {
  Scene s = parse(
      "## a hint line\n"
      "# a comment\n"
      "Display \"out\\\"put\\\\x\\n.exr\" \"file\" \"rgba\"  # trailing\n"
      "Format 320 +240 .5\n"
      "Exposure 2.5e0 +1E-1\n"
      "ScreenWindow -.5 .5 -1e-0 1.\n");
  EXPECT_EQ(s.options.display_name, "out\"put\\x\n.exr");
  EXPECT_EQ(s.options.display_type, "file");
  EXPECT_EQ(s.options.display_mode, "rgba");
  EXPECT_EQ(s.options.xres, 320);
  EXPECT_EQ(s.options.yres, 240);
  EXPECT_FLOAT_EQ(s.options.pixel_aspect, 0.5f);
  EXPECT_FLOAT_EQ(s.options.exposure_gain, 2.5f);
  EXPECT_FLOAT_EQ(s.options.exposure_gamma, 0.1f);
  EXPECT_EQ(s.options.screen_window[0], -0.5);
  EXPECT_EQ(s.options.screen_window[2], -1);
  EXPECT_EQ(s.options.screen_window[3], 1);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(RibParser, BinaryRibIsRejected) {
  expect_error("Format 10 10 1\n  \x81\x02", 2, 3, "binary RIB");
  expect_error("Format\x01 10 10 1\n", 1, 7, "non-printable");
}

TEST(RibParser, MalformedNumber) {
  expect_error("Format 1.2.3 10 1\n", 1, 8, "malformed");
}

TEST(RibParser, UnterminatedString) {
  expect_error("Format 10 10 1\nDisplay \"abc\n", 2, 9, "unterminated string");
  expect_error("Display \"a\\\"\n", 1, 9, "unterminated string");  // the quote is escaped
}

TEST(RibParser, UnterminatedArray) {
  expect_error("WorldBegin\nColor [1 0 0\nWorldEnd\n", 2, 7, "unterminated array");
  expect_error("Color [1 0", 1, 7, "unterminated array");
}

TEST(RibParser, TypeMismatches) {
  expect_error("Projection 5\n", 1, 12, "expected a string");
  expect_error("Format \"a\" 2 1\n", 1, 8, "expected a number");
  expect_error("Surface \"matte\" 3 [1]\n", 1, 17, "parameter name");
  expect_error("WorldBegin\nSurface \"matte\" \"Kd\" \"x\"\n", 2, 22, "expects 1 number");
  expect_error("Format 10 10\n", 1, 1, "missing argument");
  expect_error("Sides 1 2\n", 1, 9, "unexpected extra argument");
  expect_error("Color [1 \"a\" 2]\n", 1, 10, "mixes numbers and strings");
}

// --- NaN / Inf -------------------------------------------------------------------------------

TEST(RibParser, NonFiniteNumbersAreErrors) {
  expect_error("WorldBegin\nTranslate nan 0 0\n", 2, 11, "Translate: invalid number 'nan'");
  expect_error("WorldBegin\nScale 1 -inf 1\n", 2, 9, "Scale: invalid number '-inf'");
  expect_error("WorldBegin\nTranslate 1e999 0 0\n", 2, 11,
               "Translate: number 1e999 is out of range");
  expect_error("Format 10 10 Infinity\n", 1, 14, "Format: invalid number");
  expect_error("WorldBegin\nPatch \"bilinear\" \"P\" [0 0 0 1 0 0 0 NaN 0 1 1 0]\n", 2, 37,
               "Patch: invalid number 'NaN'");
  expect_error("WorldBegin\nSurface \"plastic\" \"Kd\" [1e400]\n", 2, 25, "Surface: number 1e400");
}

// --- structure -------------------------------------------------------------------------------

TEST(RibParser, UnbalancedBlocks) {
  expect_error("WorldBegin\nAttributeEnd\nWorldEnd\n", 2, 1, "unbalanced AttributeEnd");
  expect_error("WorldBegin\nAttributeBegin\nTransformEnd\n", 3, 1,
               "innermost open block is AttributeBegin");
  expect_error("WorldEnd\n", 1, 1, "unbalanced WorldEnd");
  expect_error("FrameEnd\n", 1, 1, "unbalanced FrameEnd");
  expect_error("FrameBegin 1\nWorldBegin\nFrameEnd\n", 3, 1, "expected WorldEnd");
  // Missing End at end of file: reported at the Begin that was never closed.
  expect_error("WorldBegin\n  AttributeBegin\n", 2, 3, "AttributeBegin is never closed");
  expect_error("FrameBegin 1\nWorldBegin\nWorldEnd\n", 1, 1, "expected FrameEnd");
  expect_error("WorldBegin\n", 1, 1, "expected WorldEnd");
}

TEST(RibParser, NestingLimit) {
  RibParseOptions o;
  o.max_nesting = 4;
  std::string text = "WorldBegin\n";
  for (int i = 0; i < 5; ++i) text += "AttributeBegin\n";
  try {
    parse(text, o);
    ADD_FAILURE();
  } catch (const RibError& e) {
    EXPECT_EQ(e.line, 6);
    EXPECT_TRUE(contains(e.what(), "nesting deeper than the limit of 4")) << e.what();
  }
  text = "WorldBegin\n";
  for (int i = 0; i < 4; ++i) text += "TransformBegin\n";
  for (int i = 0; i < 4; ++i) text += "TransformEnd\n";
  EXPECT_NO_THROW(parse(text + "WorldEnd\n", o));
}

TEST(RibParser, AttributeAndTransformBlocksRestoreState) {
  Scene s = parse(
      "WorldBegin\n"
      "Color [1 0 0]\n"
      "AttributeBegin\n"
      "  Color [0 1 0]\n"
      "  Translate 10 0 0\n"
      "  Sides 1\n" +
      kUnitBilinear +
      "AttributeEnd\n"
      "TransformBegin\n"
      "  Translate 0 10 0\n"
      "  Color [0 0 1]\n"
      "TransformEnd\n" +
      kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 2u);
  EXPECT_EQ(s.primitives[0].patch.p[0].x, 10);
  EXPECT_EQ(s.primitives[0].sides, 1);
  EXPECT_FLOAT_EQ(s.materials[s.primitives[0].material].Cs[1], 1);
  // Transform restored by both; the Color inside TransformBegin stays (transform only).
  expect_near(s.primitives[1].patch.p[0], Vec3<double>(0, 0, 0));
  EXPECT_EQ(s.primitives[1].sides, 2);
  EXPECT_FLOAT_EQ(s.materials[s.primitives[1].material].Cs[2], 1);
  EXPECT_FLOAT_EQ(s.materials[s.primitives[1].material].Cs[0], 0);
}

TEST(RibParser, FramesAndVersionAndDeclare) {
  Scene s = parse("version 3.04\nDeclare \"Kd\" \"uniform float\"\nFrameBegin 1\nFormat 64 32 1\n" +
                  kWorld + kUnitBilinear + "WorldEnd\nFrameEnd\n");
  EXPECT_EQ(s.primitives.size(), 1u);
  EXPECT_EQ(s.options.xres, 64);
  EXPECT_TRUE(s.warnings.empty());
}

// --- transforms ------------------------------------------------------------------------------

TEST(RibParser, TransformCompositionUsesRowVectors) {
  // Inside the world CTM = S * R * T (each request premultiplies): a point is scaled, then
  // rotated 90 degrees about z (x -> y), then translated; the camera adds z + 5.
  Scene s = parse(
      "Translate 0 0 5\n"
      "WorldBegin\n"
      "Translate 1 0 0\n"
      "Rotate 90 0 0 1\n"
      "Scale 2 3 1\n"
      "Patch \"bilinear\" \"P\" [1 0 0  0 1 0  0 0 1  1 1 1]\n"
      "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 1u);
  const BezierPatch<double>& p = s.primitives[0].patch;
  expect_near(p.at(0, 0), Vec3<double>(1, 2, 5));   // (1,0,0) -> (2,0,0) -> (0,2,0) -> (1,2,0)
  expect_near(p.at(0, 3), Vec3<double>(-2, 0, 5));  // (0,1,0) -> (0,3,0) -> (-3,0,0) -> (-2,0,0)
  expect_near(p.at(3, 0), Vec3<double>(1, 0, 6));   // (0,0,1)
  expect_near(p.at(3, 3), Vec3<double>(-2, 2, 6));  // (1,1,1) -> (2,3,1) -> (-3,2,1) -> (-2,2,1)
  EXPECT_FALSE(s.primitives[0].flip_normal);
}

TEST(RibParser, TransformAndConcatTransformMatrices) {
  // Transform sets the matrix as written (translation in the last row, p' = p * M);
  // ConcatTransform premultiplies: CTM = M * CTM, so M acts first.
  Scene s = parse(
      "WorldBegin\n"
      "Transform [0 1 0 0  -1 0 0 0  0 0 1 0  10 20 30 1]\n"    // rotate x->y, then translate
      "ConcatTransform [2 0 0 0  0 2 0 0  0 0 2 0  1 0 0 1]\n"  // scale 2, then +x 1
      "Patch \"bilinear\" \"P\" [1 0 0  0 0 0  0 0 1  1 1 1]\n"
      "Identity\n" +
      kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 2u);
  // (1,0,0) -> (3,0,0) -> (0,3,0) -> (10,23,30)
  expect_near(s.primitives[0].patch.at(0, 0), Vec3<double>(10, 23, 30));
  // (0,0,0) -> (1,0,0) -> (0,1,0) -> (10,21,30)
  expect_near(s.primitives[0].patch.at(0, 3), Vec3<double>(10, 21, 30));
  expect_near(s.primitives[1].patch.at(3, 3), Vec3<double>(1, 1, 0));
}

TEST(RibParser, CoordinateSystems) {
  Scene s = parse(
      "Translate 0 0 5\nWorldBegin\nTranslate 1 0 0\nCoordinateSystem \"a\"\n"
      "Identity\nCoordSysTransform \"a\"\n" +
      kUnitBilinear + "CoordSysTransform \"camera\"\n" + kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 2u);
  expect_near(s.primitives[0].patch.p[0], Vec3<double>(1, 0, 5));
  expect_near(s.primitives[1].patch.p[0], Vec3<double>(0, 0, 0));
}

TEST(RibParser, OrientationAndHandedness) {
  Scene s = parse("WorldBegin\n" + kUnitBilinear +                    // outside, det > 0
                  "AttributeBegin\nScale -1 1 1\n" + kUnitBilinear +  // det < 0
                  "ReverseOrientation\n" + kUnitBilinear +
                  "AttributeEnd\n"
                  "Orientation \"inside\"\n" +
                  kUnitBilinear + "Orientation \"lh\"\n" + kUnitBilinear + "Orientation \"rh\"\n" +
                  kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 6u);
  EXPECT_FALSE(s.primitives[0].flip_normal);
  EXPECT_TRUE(s.primitives[1].flip_normal);
  EXPECT_FALSE(s.primitives[2].flip_normal);
  EXPECT_TRUE(s.primitives[3].flip_normal);
  EXPECT_FALSE(s.primitives[4].flip_normal);
  EXPECT_TRUE(s.primitives[5].flip_normal);
  expect_error("Orientation \"sideways\"\n", 1, 13, "expected \"outside\"");
}

TEST(RibParser, ProjectionResetsTheTransform) {
  Scene s = parse("Translate 1 2 3\nProjection \"perspective\"\nTranslate 0 0 4\n" + kWorld +
                  kUnitBilinear + "WorldEnd\n");
  expect_near(s.primitives[0].patch.p[0], Vec3<double>(0, 0, 4));
  EXPECT_EQ(s.warnings.size(), 1u);
  EXPECT_FLOAT_EQ(s.options.fov, 90);
}

// --- geometry errors -------------------------------------------------------------------------

TEST(RibParser, WrongArrayLengths) {
  std::string p47 = "WorldBegin\nPatch \"bicubic\" \"P\" [";
  for (int i = 0; i < 47; ++i) p47 += "0 ";
  expect_error(p47 + "]\n", 2, 21, "needs 48 numbers (16 points x 3), got 47");
  expect_error("WorldBegin\nPatch \"bilinear\" \"P\" [0 0 0]\n", 2, 22, "needs 12 numbers");
  expect_error("WorldBegin\nPatch \"bicubic\"\n", 2, 1, "missing \"P\"");
  expect_error("WorldBegin\nPatch \"trilinear\" \"P\" []\n", 2, 7, "unknown patch type");
  expect_error("ScreenWindow [-1 1 -1]\n", 1, 14, "got an array of 3");
  expect_error("Transform [1 0 0 0 1]\n", 1, 11, "16 numbers");
}

TEST(RibParser, WrongPatchMeshCounts) {
  expect_error(
      "WorldBegin\nPatchMesh \"bicubic\" 4 \"nonperiodic\" 4 \"nonperiodic\" \"P\" [0 0 0]\n", 2,
      57, "needs 48 numbers (16 points x 3), got 3");
  expect_error("WorldBegin\nPatchMesh \"bicubic\" 3 \"nonperiodic\" 4 \"nonperiodic\" \"P\" []\n",
               2, 21, "needs 4 + k*3 points in u, got 3");
  expect_error("WorldBegin\nPatchMesh \"bicubic\" 4 \"periodic\" 4 \"nonperiodic\" \"P\" []\n", 2,
               21, "multiple of 3");
  expect_error("WorldBegin\nPatchMesh \"bilinear\" 2 \"nonperiodic\" 1 \"nonperiodic\" \"P\" []\n",
               2, 38, "at least 2 points in v");
  expect_error("WorldBegin\nPatchMesh \"bicubic\" 4 \"wrapped\" 4 \"nonperiodic\" \"P\" []\n", 2,
               23, "unknown wrap mode");
}

TEST(RibParser, OptionValueErrors) {
  expect_error("PixelSamples 0 4\n", 1, 1, "must be positive");
  expect_error("PixelSamples 4 -1\n", 1, 1, "must be positive");
  expect_error("Format 0 480 1\n", 1, 1, "must be positive");
  expect_error("Format 640 480 0\n", 1, 1, "must be positive");
  expect_error("Format 640.5 480 1\n", 1, 8, "expected an integer");
  expect_error("ShadingRate 0\n", 1, 1, "ShadingRate must be positive");
  expect_error("WorldBegin\nShadingRate -2\n", 2, 1, "ShadingRate must be positive");
  expect_error("WorldBegin\nBasis \"bezier\" 3 \"nurbs\" 3\n", 2, 18, "unknown basis \"nurbs\"");
  expect_error("WorldBegin\nSides 3\n", 2, 7, "expected 1 or 2");
}

TEST(RibParser, FileErrors) {
  try {
    reyes::parse_rib_file("/nonexistent/dir/scene.rib");
    ADD_FAILURE();
  } catch (const RibError& e) {
    EXPECT_EQ(e.file, "/nonexistent/dir/scene.rib");
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/dir/scene.rib: error: cannot open", 0), 0u)
        << e.what();
  }
  expect_error("WorldBegin\n  ReadArchive \"does-not-exist.rib\"\n", 2, 3, "cannot read archive");
}

// --- warnings --------------------------------------------------------------------------------

TEST(RibParser, UnknownRequestWarnsAndSkipsItsArguments) {
  std::ostringstream out;
  RibParseOptions o;
  o.warnings = &out;
  Scene s = parse("WorldBegin\n  FooBar 1 \"x\" [2 3]\n" + kUnitBilinear + "WorldEnd\n", o);
  EXPECT_EQ(s.primitives.size(), 1u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0].rfind("test.rib:2:3: warning: unknown request 'FooBar'", 0), 0u)
      << s.warnings[0];
  EXPECT_EQ(out.str(), s.warnings[0] + "\n");
}

TEST(RibParser, UnsupportedGeometryGivesOneWarningPerKind) {
  Scene s = parse(
      "WorldBegin\nPoints \"P\" [0 0 0]\nBlobby 1 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] "
      "[\"\"]\n"
      "Points \"P\" [0 0 0]\nPoints \"P\" [1 1 1] \"uniform float foo\" [1]\n"
      "Blobby 1 [1001 0] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [\"\"]\n" +
      kUnitBilinear + "WorldEnd\n");
  EXPECT_EQ(s.primitives.size(), 1u);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0], "test.rib: warning: skipped 3 Points primitive(s): not supported yet");
  EXPECT_EQ(s.warnings[1], "test.rib: warning: skipped 2 Blobby primitive(s): not supported yet");
}

TEST(RibParser, UnknownParametersWarnOncePerRequestAndName) {
  Scene s = parse(
      "WorldBegin\nSurface \"plastic\" \"Kd\" [1] \"foo\" [1]\n"
      "Surface \"plastic\" \"uniform float foo\" [2] \"bar\" \"x\"\n"
      "Surface \"matte\" \"float Kd\" [0.25]\nWorldEnd\n");
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_TRUE(contains(s.warnings[0], "test.rib:2:28: warning: Surface: unknown parameter \"foo\""))
      << s.warnings[0];
  EXPECT_TRUE(contains(s.warnings[1], "\"bar\"")) << s.warnings[1];
}

TEST(RibParser, NoticesAndIgnoredAttributes) {
  Scene s = parse(
      "WorldBegin\nLightSource \"ambientlight\" 1\nIlluminate 1 0\nIlluminate 1 1\n"
      "Attribute \"displacementbound\" \"sphere\" [0.5]\n"
      "Attribute \"identifier\" \"name\" \"x\"\nAttribute \"identifier\" \"name\" \"y\"\n"
      "GeometricApproximation \"flatness\" 0.5\nOpacity [0.5 0.5 0.5]\nOpacity 1 1 1\n"
      "Opacity [0.2 0.2 0.2]\n" +
      kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.warnings.size(), 4u);
  EXPECT_TRUE(contains(s.warnings[0], "Illuminate"));
  EXPECT_TRUE(contains(s.warnings[1], "identifier"));
  EXPECT_TRUE(contains(s.warnings[2], "GeometricApproximation is ignored"));
  EXPECT_TRUE(contains(s.warnings[3], "only opaque surfaces are supported; Opacity ignored"));
  EXPECT_FLOAT_EQ(s.materials[s.primitives[0].material].Os[0], 1);
}

TEST(RibParser, OptionsAfterWorldBeginWarn) {
  Scene s = parse("Format 100 50 1\nWorldBegin\nFormat 10 10 1\nPixelSamples 8 8\nWorldEnd\n");
  EXPECT_EQ(s.options.xres, 100);
  EXPECT_EQ(s.options.pixel_samples_x, 2);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0].rfind("test.rib:3:1: warning: Format:", 0), 0u) << s.warnings[0];
}

// --- options, surfaces, lights ---------------------------------------------------------------

TEST(RibParser, Options) {
  Scene s = parse(
      "Format 320 240 1\nPixelSamples 3 5\nShadingRate 0.25\nPixelFilter \"catmullrom\" 3 4\n"
      "Exposure 1.5 2.2\nHider \"hidden\" \"jitter\" [0]\nClipping 0.1 100\n"
      "Option \"limits\" \"gridsize\" [64] \"eyesplits\" [5] \"bucketsize\" [32 8]\n"
      "Projection \"perspective\" \"fov\" [45]\n");
  const reyes::RenderOptions& o = s.options;
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  EXPECT_EQ(o.pixel_samples_x, 3);
  EXPECT_EQ(o.pixel_samples_y, 5);
  EXPECT_FLOAT_EQ(o.shading_rate, 0.25f);
  EXPECT_EQ(o.filter.type, reyes::FilterType::kCatmullRom);
  EXPECT_FLOAT_EQ(o.filter.xwidth, 3);
  EXPECT_FLOAT_EQ(o.filter.ywidth, 4);
  EXPECT_FLOAT_EQ(o.exposure_gain, 1.5f);
  EXPECT_FLOAT_EQ(o.exposure_gamma, 2.2f);
  EXPECT_FALSE(o.jitter);
  EXPECT_EQ(o.camera.near_clip, 0.1);
  EXPECT_EQ(o.camera.far_clip, 100);
  EXPECT_EQ(o.grid_size, 64);
  EXPECT_EQ(o.eye_splits, 5);
  EXPECT_EQ(o.bucket_size[0], 32);
  EXPECT_EQ(o.bucket_size[1], 8);
  EXPECT_FLOAT_EQ(o.fov, 45);

  Scene d = parse(
      "PixelFilter \"sinc\" 4 4\nOption \"searchpath\" \"shader\" \"x\"\n"
      "Option \"searchpath\" \"texture\" \"x\"\nHider \"raytrace\"\n");
  EXPECT_EQ(d.options.filter.type, reyes::FilterType::kGaussian);
  EXPECT_FLOAT_EQ(d.options.filter.xwidth, 2);
  EXPECT_EQ(d.warnings.size(), 3u);
  // Defaults: orthographic, 640x480, near clip 1e-3.
  Scene e = parse("");
  EXPECT_EQ(e.options.camera.projection, reyes::Projection::kOrthographic);
  EXPECT_EQ(e.options.camera.near_clip, 1e-3);
  ASSERT_EQ(e.materials.size(), 1u);
  EXPECT_EQ(e.materials[0].surface, reyes::SurfaceType::kDefault);
}

TEST(RibParser, DiceWatertightOption) {
  EXPECT_TRUE(parse("").options.crack_free_dicing);  // crack-free by default
  EXPECT_FALSE(parse("Option \"dice\" \"watertight\" [0]\n").options.crack_free_dicing);
  EXPECT_TRUE(parse("Option \"dice\" \"watertight\" [1]\n").options.crack_free_dicing);
  expect_error("Format 8 8 1\nOption \"dice\" \"watertight\" [2]\n", 2, 28, "0 or 1");
}

TEST(RibParser, ScreenWindowForNonSquareFormats) {
  Scene wide = parse("Format 640 480 1\n");
  EXPECT_NEAR(wide.options.camera.screen_left, -4.0 / 3, 1e-12);
  EXPECT_NEAR(wide.options.camera.screen_right, 4.0 / 3, 1e-12);
  EXPECT_EQ(wide.options.camera.screen_bottom, -1);
  EXPECT_EQ(wide.options.camera.screen_top, 1);
  Scene tall = parse("Format 480 640 1\n");
  EXPECT_EQ(tall.options.camera.screen_left, -1);
  EXPECT_EQ(tall.options.camera.screen_right, 1);
  EXPECT_NEAR(tall.options.camera.screen_bottom, -4.0 / 3, 1e-12);
  EXPECT_NEAR(tall.options.camera.screen_top, 4.0 / 3, 1e-12);
  Scene pixel = parse("Format 400 400 2\n");  // non-square pixels: frame aspect 2
  EXPECT_NEAR(pixel.options.camera.screen_right, 2, 1e-12);
  Scene frame = parse("Format 640 480 1\nFrameAspectRatio 2\n");
  EXPECT_NEAR(frame.options.camera.screen_left, -2, 1e-12);
  Scene win = parse("Format 640 480 1\nScreenWindow -3 1 -0.5 2\n");
  EXPECT_EQ(win.options.camera.screen_left, -3);
  EXPECT_EQ(win.options.camera.screen_right, 1);
  EXPECT_EQ(win.options.camera.screen_bottom, -0.5);
  EXPECT_EQ(win.options.camera.screen_top, 2);
  EXPECT_EQ(win.options.camera.xres, 640);
}

TEST(RibParser, SurfacesBecomeDedupedMaterials) {
  Scene s = parse("WorldBegin\n" + kUnitBilinear +  // default material
                  "Surface \"matte\"\n" + kUnitBilinear + "Color 1 0 0\n" + kUnitBilinear +
                  "Surface \"metal\" \"roughness\" [0.3]\n" + kUnitBilinear +
                  "Surface \"matte\"\nColor [1 1 1]\n" + kUnitBilinear +  // dedupes with #1
                  "Surface \"showuv\"\n" + kUnitBilinear + "Surface \"wood\"\n" + kUnitBilinear +
                  "Surface \"plastic\"\n" + kUnitBilinear + "WorldEnd\n");
  ASSERT_EQ(s.primitives.size(), 8u);
  EXPECT_EQ(s.primitives[0].material, 0);
  EXPECT_EQ(s.primitives[4].material, s.primitives[1].material);
  EXPECT_NE(s.primitives[2].material, s.primitives[1].material);
  EXPECT_EQ(s.primitives[6].material, 0);  // unknown surface: defaultsurface, Cs 1 1 1
  const auto& m = s.materials;
  EXPECT_EQ(m[s.primitives[1].material].surface, reyes::SurfaceType::kMatte);
  EXPECT_FLOAT_EQ(m[s.primitives[1].material].Kd, 1);
  EXPECT_FLOAT_EQ(m[s.primitives[2].material].Cs[1], 0);
  EXPECT_EQ(m[s.primitives[3].material].surface, reyes::SurfaceType::kMetal);
  EXPECT_FLOAT_EQ(m[s.primitives[3].material].roughness, 0.3f);
  EXPECT_FLOAT_EQ(m[s.primitives[3].material].Ks, 1);
  EXPECT_EQ(m[s.primitives[5].material].surface, reyes::SurfaceType::kShowUV);
  const reyes::Material& plastic = m[s.primitives[7].material];
  EXPECT_FLOAT_EQ(plastic.Kd, 0.5f);
  EXPECT_FLOAT_EQ(plastic.Ks, 0.5f);
  EXPECT_FLOAT_EQ(plastic.roughness, 0.1f);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_TRUE(contains(s.warnings[0], "unknown surface 'wood': using defaultsurface"));
  // Lit surfaces (matte, metal, plastic) and no LightSource: they would render black.
  EXPECT_TRUE(contains(s.warnings[1], "no light source reaches the")) << s.warnings[1];
  EXPECT_EQ(s.materials.size(), 6u);
}

TEST(RibParser, LightsAreTransformedToCameraSpace) {
  Scene s = parse(
      "Translate 0 0 10\nWorldBegin\n"
      "LightSource \"distantlight\" 1 \"intensity\" [2] \"lightcolor\" [1 0.5 0.25] "
      "\"from\" [0 0 0] \"to\" [0 -1 0]\n"
      "AttributeBegin\nRotate 90 0 0 1\n"
      "LightSource \"pointlight\" \"key\" \"from\" [1 0 0]\nAttributeEnd\n"
      "LightSource \"ambientlight\" 3\nLightSource \"spotlight\" 4\nWorldEnd\n");
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].type, reyes::LightType::kDistant);
  EXPECT_FLOAT_EQ(s.lights[0].color[0], 2);
  EXPECT_FLOAT_EQ(s.lights[0].color[1], 1);
  EXPECT_FLOAT_EQ(s.lights[0].color[2], 0.5f);
  EXPECT_FLOAT_EQ(s.lights[0].direction[1], -1);
  EXPECT_FLOAT_EQ(s.lights[0].direction[2], 0);
  EXPECT_EQ(s.lights[1].type, reyes::LightType::kPoint);
  EXPECT_NEAR(s.lights[1].position[0], 0, 1e-6);
  EXPECT_NEAR(s.lights[1].position[1], 1, 1e-6);
  EXPECT_NEAR(s.lights[1].position[2], 10, 1e-6);
  EXPECT_EQ(s.lights[2].type, reyes::LightType::kAmbient);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_TRUE(contains(s.warnings[0], "unknown light 'spotlight'"));
}

// --- ReadArchive -----------------------------------------------------------------------------

class ReadArchive : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = std::make_unique<reyes::test::ScratchDir>();
    dir_ = scratch_->path();
    std::filesystem::create_directories(dir_ / "sub");
  }
  void TearDown() override { scratch_.reset(); }
  std::string write(const std::string& rel, const std::string& text) {
    std::ofstream(dir_ / rel) << text;
    return (dir_ / rel).string();
  }
  std::unique_ptr<reyes::test::ScratchDir> scratch_;
  std::filesystem::path dir_;
};

TEST_F(ReadArchive, NestedArchivesResolveRelativeToTheIncludingFile) {
  std::string main =
      write("main.rib", "WorldBegin\nReadArchive \"sub/a.rib\"\n" + kUnitBilinear + "WorldEnd\n");
  write("sub/a.rib", "Color [0 1 0]\nReadArchive \"b.rib\"\n" + kUnitBilinear);
  write("sub/b.rib", "# b\nTranslate 0 0 1\n");
  Scene s = reyes::parse_rib_file(main);
  EXPECT_TRUE(s.warnings.empty());
  ASSERT_EQ(s.primitives.size(), 2u);
  EXPECT_EQ(s.primitives[0].patch.p[0].z, 1);  // the archive's Translate applies
  EXPECT_EQ(s.primitives[0].source_line, 3u);  // line 3 of sub/a.rib
  EXPECT_FLOAT_EQ(s.materials[s.primitives[1].material].Cs[0], 0);
}

TEST_F(ReadArchive, MessagesNameTheArchive) {
  std::string main = write("main.rib", "WorldBegin\nReadArchive \"sub/a.rib\"\nWorldEnd\n");
  std::string a = write("sub/a.rib", "Color [0 1 0]\n\n  Unknown 1\n  Translate 0 inf 0\n");
  try {
    reyes::parse_rib_file(main);
    ADD_FAILURE();
  } catch (const RibError& e) {
    EXPECT_EQ(e.file, a);
    EXPECT_EQ(e.line, 4);
    EXPECT_EQ(e.column, 15);
    EXPECT_EQ(std::string(e.what()).rfind(a + ":4:15: error: Translate:", 0), 0u) << e.what();
  }
  write("sub/a.rib", "  Unknown 1\n");
  Scene s = reyes::parse_rib_file(main);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0].rfind(a + ":1:3: warning:", 0), 0u) << s.warnings[0];
}

TEST_F(ReadArchive, MissingAndRecursiveArchivesAreErrors) {
  std::string main = write("main.rib", "WorldBegin\n  ReadArchive \"nope.rib\"\nWorldEnd\n");
  try {
    reyes::parse_rib_file(main);
    ADD_FAILURE();
  } catch (const RibError& e) {
    EXPECT_EQ(e.file, main);
    EXPECT_EQ(e.line, 2);
    EXPECT_EQ(e.column, 3);
    EXPECT_TRUE(contains(e.what(), "nope.rib"));
  }
  std::string loop = write("loop.rib", "ReadArchive \"loop.rib\"\n");
  try {
    reyes::parse_rib_file(loop);
    ADD_FAILURE();
  } catch (const RibError& e) {
    EXPECT_TRUE(contains(e.what(), "ReadArchive nesting deeper than the limit")) << e.what();
    EXPECT_EQ(e.line, 1);
  }
}

TEST_F(ReadArchive, ParseRibStringUsesBaseDir) {
  write("sub/a.rib", kUnitBilinear);
  Scene s = reyes::parse_rib_string("WorldBegin\nReadArchive \"sub/a.rib\"\nWorldEnd\n", "inline",
                                    {}, dir_.string());
  EXPECT_EQ(s.primitives.size(), 1u);
  EXPECT_EQ(s.source_path, "inline");
}
