// The range in which `reyes render` calls the nearest-neighbour fill sound, checked against
// the precise rasterizer on the fixtures it was measured on: at kNearestSoundShadingRate the
// nearest fill leaves no interior pixel see-through where bbox covers it, at shading rate 2 it
// leaves many; and render warns exactly outside the range.
#include "reyes/compare/rasterizer_soundness.h"

#include <gtest/gtest.h>

#include "process_helpers.h"
#include "reyes/backend/render.h"
#include "reyes/compare/pixel_samples.h"
#include "reyes/compare/sweep_error.h"
#include "reyes/scene/rib_parser.h"

namespace {

int64_t holes(const std::string& fixture, float shading_rate) {
  reyes::Scene scene = reyes::parse_rib_file(std::string(REYES_FIXTURES_DIR) + "/" + fixture);
  scene.options.xres = scene.options.yres = 160;
  scene.options.shading_rate = shading_rate;
  reyes::strata_for_spp(4, scene.options.pixel_samples_x, scene.options.pixel_samples_y);
  reyes::update_camera(scene.options);
  reyes::RenderSettings bbox, nearest;
  nearest.rasterizer = reyes::Rasterizer::kNearest;
  const reyes::Image precise = reyes::render_frame(scene, bbox).image;
  const reyes::Image fill = reyes::render_frame(scene, nearest).image;
  return reyes::point_error(fill, precise, reyes::silhouette_band(precise)).see_through_pixels;
}

TEST(RasterizerSoundness, NearestLeavesNoHoleInsideTheSoundRange) {
  for (const char* fixture : {"teapot.rib", "eye_split.rib"}) {
    EXPECT_EQ(holes(fixture, reyes::kNearestSoundShadingRate), 0) << fixture;
    EXPECT_GT(holes(fixture, 2.0f), 100) << fixture;
  }
}

TEST(RasterizerSoundness, RenderWarnsOutsideTheRangeOnly) {
  reyes::Scene scene;
  reyes::RenderSettings s;
  scene.options.shading_rate = 4;
  EXPECT_EQ(reyes::rasterizer_soundness_warning(scene, s), "");  // bbox is always sound
  s.rasterizer = reyes::Rasterizer::kNearest;
  EXPECT_NE(reyes::rasterizer_soundness_warning(scene, s).find("see-through holes"),
            std::string::npos);
  scene.options.shading_rate = reyes::kNearestSoundShadingRate;
  EXPECT_EQ(reyes::rasterizer_soundness_warning(scene, s), "");

  const std::string out = ::testing::TempDir() + "/soundness";
  const std::string cmd = std::string(REYES_BIN) + " render " + REYES_FIXTURES_DIR +
                          "/sphere.rib --resolution 32x32 --raster nearest -o " + out + ".exr";
  ASSERT_EQ(reyes::test::run_command(cmd + " > " + out + ".log 2>&1"), 0);
  EXPECT_NE(
      reyes::test::read_text(out + ".log").find("warning: --raster nearest at shading rate 1"),
      std::string::npos)
      << reyes::test::read_text(out + ".log");
  ASSERT_EQ(reyes::test::run_command(cmd + " --shading-rate 0.5 > " + out + ".log 2>&1"), 0);
  EXPECT_EQ(reyes::test::read_text(out + ".log").find("warning"), std::string::npos)
      << reyes::test::read_text(out + ".log");
}

}  // namespace
