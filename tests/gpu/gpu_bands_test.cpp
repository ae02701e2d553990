// GPU bands (GpuSettings::band_rows, frame_driver.cu): a frame sampled band by band, each band's
// sample buffer only its rows and the filter's reach around them, is the whole frame's image bit
// for bit, static and moving (each time/lens strategy), for both schedules, band heights that do
// and do not divide the frame and a filter that reaches several rows; and a sample buffer over
// --gpu-max-memory is sampled in bands instead of refused. Skips where no CUDA device is present.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "gpu/gpu_test_support.h"
#include "reyes/frame/resource_limits.h"

namespace reyes {
namespace {

using namespace gpu_test;

void expect_same_image(const FrameOutput& banded, const FrameOutput& whole,
                       const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(banded.image.data.size(), whole.image.data.size());
  size_t differ = 0;
  for (size_t i = 0; i < whole.image.data.size(); ++i)
    differ += std::memcmp(&banded.image.data[i], &whole.image.data[i], sizeof(float)) != 0;
  EXPECT_EQ(differ, 0u) << "values differ in bits";
  // Pixels' covered samples are counted once, by the band that filters them.
  EXPECT_EQ(banded.stats.samples_covered, whole.stats.samples_covered);
  EXPECT_EQ(banded.stats.micropolygons, whole.stats.micropolygons);
  EXPECT_EQ(banded.stats.counters.at("resolve.missed_samples"), 0u);
}

TEST(GpuBands, StaticFramesEqualTheWholeFrameForEverySchedule) {
  REYES_REQUIRE_GPU();
  Scene scene = fixture("teapot.rib", "200x150", 4);
  // A gaussian 8 px wide reaches 4 rows above and below each band.
  scene.options.filter.type = FilterType::kGaussian;
  scene.options.filter.xwidth = scene.options.filter.ywidth = 8;
  for (GpuSchedule schedule : {GpuSchedule::kMegakernel, GpuSchedule::kMultipass}) {
    RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
    const FrameOutput whole = gpu_render(scene, s, schedule);
    EXPECT_EQ(whole.stats.counters.at("bands"), 1u);
    for (int rows : {1, 7, 64}) {
      s.gpu.band_rows = rows;
      const FrameOutput banded = gpu_render(scene, s, schedule);
      EXPECT_EQ(banded.stats.counters.at("bands"), uint64_t((150 + rows - 1) / rows));
      expect_same_image(
          banded, whole,
          std::string(schedule_label(schedule)) + " bands of " + std::to_string(rows));
    }
  }
}

TEST(GpuBands, NearestRasterizerAndDirectFilterEqualTheWholeFrame) {
  REYES_REQUIRE_GPU();
  const Scene scene = fixture("eye_split.rib", "160x120", 4);
  RenderSettings s = settings_with(Rasterizer::kNearest, false);
  s.gpu.filter = GpuFilter::kDirect;
  const FrameOutput whole = gpu_render(scene, s, GpuSchedule::kMegakernel);
  s.gpu.band_rows = 9;
  expect_same_image(gpu_render(scene, s, GpuSchedule::kMegakernel), whole, "nearest, direct");
}

class GpuMovingBands : public ::testing::TestWithParam<TimeLensStrategy> {};

TEST_P(GpuMovingBands, MovingFramesEqualTheWholeFrame) {
  REYES_REQUIRE_GPU();
  for (const char* name : {"mb_spin.rib", "dof_row.rib", "mbdof_teapot.rib"}) {
    const Scene scene = fixture(name, "96x72", 8);
    RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
    s.time_lens = GetParam();
    s.repeat_tile = 3;
    const FrameOutput whole = gpu_render(scene, s, GpuSchedule::kMegakernel);
    for (int rows : {5, 32}) {
      s.gpu.band_rows = rows;
      expect_same_image(gpu_render(scene, s, GpuSchedule::kMegakernel), whole,
                        std::string(name) + " " + time_lens_name(GetParam()) + " bands of " +
                            std::to_string(rows));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Strategies, GpuMovingBands,
                         ::testing::Values(TimeLensStrategy::kCoherent, TimeLensStrategy::kRandom,
                                           TimeLensStrategy::kRepetitive));

// The teapot at 1280x720 x 16 samples (a 442 MB sample buffer and an 18 MB image) rendered
// whole, and the settings that put it under a 384 MiB limit.
struct TeapotOverTheLimit {
  Scene scene = fixture("teapot.rib", "1280x720", 16);
  RenderSettings settings = settings_with(Rasterizer::kBoundingBox, false);
  FrameOutput whole = gpu_render(scene, settings, GpuSchedule::kMegakernel);
  TeapotOverTheLimit() { settings.gpu.max_device_memory = uint64_t(384) << 20; }
};

TEST(GpuBands, ASampleBufferOverTheMemoryLimitIsSampledInBands) {
  REYES_REQUIRE_GPU();
  // The geometry pools at the default capacities (~260 MiB) leave bands of under 200 rows.
  TeapotOverTheLimit t;
  const FrameOutput banded = gpu_render(t.scene, t.settings, GpuSchedule::kMegakernel);
  EXPECT_GT(banded.stats.counters.at("bands"), 1u);
  expect_same_image(banded, t.whole, "384 MiB");
  // Stage data keep every sample at once: the same limit refuses them.
  t.settings.keep_stage_data = true;
  EXPECT_THROW(gpu_render(t.scene, t.settings, GpuSchedule::kMegakernel), ResourceLimitExceeded);
}

TEST(GpuBands, PoolsThatGrowPastTheLimitStartTheirBandAgainInShorterBands) {
  REYES_REQUIRE_GPU();
  // Tiny starting capacities: the first band is sized for pools that then grow (x4 a rerun)
  // past the limit; that band starts again in bands sized at the grown pools, and the image is
  // still the whole frame's.
  TeapotOverTheLimit t;
  const FrameOutput banded = gpu_render(t.scene, t.settings, GpuSchedule::kMegakernel, 1024);
  EXPECT_GT(banded.stats.counters.at("bands"), 1u);
  EXPECT_GT(banded.stats.counters.at("bands.restarted"), 0u);
  expect_same_image(banded, t.whole, "384 MiB from 1024-item capacities");
}

}  // namespace
}  // namespace reyes
