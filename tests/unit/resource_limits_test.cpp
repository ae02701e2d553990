// Resource limits (reyes/frame/resource_limits.h): the memory estimate against closed forms and
// against the renderer's own counts and the kernel's peak RSS, the limits that refuse a frame
// before it allocates, and the split's work-item cap.
#include "reyes/frame/resource_limits.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "command_fixture.h"
#include "process_helpers.h"
#include "reyes/backend/render.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/frame/frame_setup.h"
#include "reyes/scene/rib_parser.h"
#include "test_scenes.h"

namespace fs = std::filesystem;

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REYES_HAS_ADDRESS_SANITIZER 1
#endif
#endif
#ifndef REYES_HAS_ADDRESS_SANITIZER
#define REYES_HAS_ADDRESS_SANITIZER 0
#endif

namespace reyes {
namespace {

const char* const kBigFormat =
    "Format 1000000 1000000 1\n"
    "Projection \"perspective\" \"fov\" 45\n"
    "Translate 0 0 5\n"
    "WorldBegin\n"
    "Patch \"bilinear\" \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 0]\n"
    "WorldEnd\n";

// A flat, screen-aligned w x h pixel rectangle in an orthographic raster scene.
Scene rectangle_scene(int W, int H, int strata, double w, double h, float shading_rate) {
  Scene s = test::orthographic_raster_scene(W, H, strata);
  s.options.shading_rate = shading_rate;
  Primitive prim;
  prim.material = 1;
  prim.patch = test::flat_patch(10, 10, 10 + w, 10 + h, 5.0);
  s.primitives.push_back(prim);
  return s;
}

TEST(ResourceLimits, SampleBufferAndImageTermsAreTheClosedForm) {
  const Scene s = rectangle_scene(64, 48, 4, 20, 10, 1);
  RenderSettings cpu;
  const FrameMemoryEstimate e = estimate_frame_memory(s, cpu);
  EXPECT_EQ(e.samples, 64.0 * 48 * 16);
  EXPECT_EQ(e.bytes_per_sample, 28.5);  // position 8, key 8, colour 12, winner ids 0.5
  EXPECT_EQ(e.sample_buffers, 64.0 * 48 * 16 * 28.5);
  EXPECT_EQ(e.image, 64.0 * 48 * (5 * 4 + 4));  // R G B A Z floats and an RGBA preview
  cpu.keep_stage_data = true;
  EXPECT_EQ(estimate_frame_memory(s, cpu).bytes_per_sample, 68.5);  // + winners, dump records
  RenderSettings gpu;
  gpu.backend = Backend::kGpu;
  EXPECT_EQ(estimate_frame_memory(s, gpu).sample_buffers, 0.0);  // on the device, not the host
  gpu.keep_stage_data = true;
  EXPECT_EQ(estimate_frame_memory(s, gpu).bytes_per_sample, 60.0);
}

TEST(ResourceLimits, BucketRowsHoldAFewRowsOfSamples) {
  // 1920x1080 at 16 spp, rows of 16, the default gaussian 2 (reach 1 row): the row being
  // filtered, the one above it and the one being sampled: 48 rows of samples, not 1080.
  Scene s = rectangle_scene(1920, 1080, 4, 20, 10, 1);
  const FrameMemoryEstimate e = estimate_frame_memory(s, RenderSettings{});
  EXPECT_EQ(e.bucket_rows, 48);
  EXPECT_EQ(e.samples, 1920.0 * 48 * 16);
  EXPECT_NE(e.describe().find("48 rows at once"), std::string::npos) << e.describe();
  // A filter reaching 4 rows with rows of 1: 2 + 4 rows.
  s.options.bucket_size[1] = 1;
  s.options.filter.xwidth = s.options.filter.ywidth = 8;
  EXPECT_EQ(estimate_frame_memory(s, RenderSettings{}).bucket_rows, 6);
  // Stage data: the whole frame.
  RenderSettings keep;
  keep.keep_stage_data = true;
  EXPECT_EQ(estimate_frame_memory(s, keep).samples, 1920.0 * 1080 * 16);
  EXPECT_EQ(estimate_frame_memory(s, keep).bucket_rows, 0);
}

TEST(ResourceLimits, DefocusedFramesHoldBucketRowsWithTheirTimeLensPattern) {
  const Scene dof = parse_rib_string(
      "Format 1920 1080 1\nPixelSamples 4 4\nProjection \"perspective\" \"fov\" 40\n"
      "DepthOfField 2.8 0.05 5\nWorldBegin\n"
      "Patch \"bilinear\" \"P\" [-1 -1 5  1 -1 5  -1 1 5  1 1 5]\nWorldEnd\n",
      "dof.rib");
  RenderSettings random;
  random.time_lens = TimeLensStrategy::kRandom;
  const FrameMemoryEstimate e = estimate_frame_memory(dof, random);
  // Rows of 128 by default for 3D-sampled frames (bucket_row_height): 3 x 128 rows held.
  EXPECT_EQ(e.bucket_rows, 384);
  EXPECT_EQ(e.samples, 1920.0 * 384 * 16);
  // The random strategy's time, lens position and time stratum per sample (made per row).
  EXPECT_EQ(e.bytes_per_sample, 28.5 + 14.0);
  // Coherent: one pattern of spp entries for the whole frame.
  RenderSettings coherent;
  coherent.time_lens = TimeLensStrategy::kCoherent;
  EXPECT_EQ(estimate_frame_memory(dof, coherent).bytes_per_sample, 28.5);
}

TEST(ResourceLimits, GeometryEstimateFollowsTheRenderersMicropolygonCount) {
  // A 40 x 30 px rectangle at shading rate 0.25: 4800 micropolygons by area; the renderer's
  // own count must agree (within its rounding of dice rates to whole grids).
  for (float rate : {1.0f, 0.25f}) {
    const Scene s = rectangle_scene(128, 96, 1, 40, 30, rate);
    const FrameMemoryEstimate e = estimate_frame_memory(s, RenderSettings{});
    // Crack-free dicing (the default) doubles the estimate: its power-of-two edge rates.
    EXPECT_DOUBLE_EQ(e.micropolygons, 2 * 40 * 30 / double(rate));
    const FrameOutput out = render_cpu(s, RenderSettings{});
    EXPECT_GT(double(out.stats.micropolygons), 0.8 * e.micropolygons) << rate;
    EXPECT_LT(double(out.stats.micropolygons), 1.25 * e.micropolygons) << rate;
  }
  // Off screen: nothing.
  Scene off = rectangle_scene(64, 48, 1, 10, 10, 1);
  off.primitives[0].patch = test::flat_patch(500, 500, 510, 510, 5);
  EXPECT_EQ(estimate_frame_memory(off, RenderSettings{}).micropolygons, 0.0);
}

TEST(ResourceLimits, RefusesAFrameOverTheMemoryLimitBeforeRendering) {
  const Scene s = parse_rib_string(kBigFormat, "big.rib");
  RenderSettings settings;
  try {
    render_frame(s, settings);
    FAIL() << "rendered a 10^12-pixel frame";
  } catch (const ResourceLimitExceeded& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("1000000x1000000 at 4 spp"), std::string::npos) << m;
    EXPECT_NE(m.find("needs an estimated"), std::string::npos) << m;
    EXPECT_NE(m.find("MemAvailable"), std::string::npos) << m;
    EXPECT_NE(m.find("lower --resolution"), std::string::npos) << m;
  }
  // With the memory allowed, the 32-bit sample index of the whole-frame sampler (which a
  // render keeping stage data uses) still refuses it.
  settings.max_memory_bytes = UINT64_MAX;
  settings.keep_stage_data = true;
  try {
    check_frame_resources(s, settings);
    FAIL() << "4e12 samples accepted";
  } catch (const ResourceLimitExceeded& e) {
    EXPECT_NE(std::string(e.what()).find("32-bit sample indices"), std::string::npos) << e.what();
  }
  settings.keep_stage_data = false;
  // A small explicit limit names --max-memory.
  const Scene small = rectangle_scene(64, 64, 4, 10, 10, 1);
  settings.max_memory_bytes = 1 << 16;
  try {
    check_frame_resources(small, settings);
    FAIL() << "64 KiB limit not applied";
  } catch (const ResourceLimitExceeded& e) {
    EXPECT_NE(std::string(e.what()).find("(--max-memory)"), std::string::npos) << e.what();
  }
  settings.max_memory_bytes = 1 << 30;
  EXPECT_NO_THROW(check_frame_resources(small, settings));
}

TEST(ResourceLimits, WorkItemCapStopsAPathologicalSplit) {
  // A 60 x 60 px rectangle at shading rate 0.0001 would split into ~140 thousand grids.
  const Scene s = rectangle_scene(64, 64, 1, 60, 60, 1e-4f);
  RenderSettings settings;
  settings.max_work_items = 1000;
  try {
    render_cpu(s, settings);
    FAIL() << "split past the work-item cap";
  } catch (const ResourceLimitExceeded& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("more than 1000 work items"), std::string::npos) << m;
    EXPECT_NE(m.find("--max-work-items"), std::string::npos) << m;
  }
  // The same frame at a sane rate is far below the default cap.
  const FrameOutput ok = render_cpu(rectangle_scene(64, 64, 1, 60, 60, 1), RenderSettings{});
  EXPECT_LT(ok.stats.bound_tests, kDefaultMaxWorkItems);
  EXPECT_GT(ok.stats.grids, 0u);
}

TEST(ResourceLimits, ParsesMemorySizes) {
  uint64_t b = 0;
  ASSERT_TRUE(parse_byte_size("8G", b));
  EXPECT_EQ(b, 8ull << 30);
  ASSERT_TRUE(parse_byte_size("512MiB", b));
  EXPECT_EQ(b, 512ull << 20);
  ASSERT_TRUE(parse_byte_size("1.5k", b));
  EXPECT_EQ(b, 1536u);
  ASSERT_TRUE(parse_byte_size("4096", b));
  EXPECT_EQ(b, 4096u);
  for (const char* bad : {"", "G", "8X", "-1G", "8GG", "nan", "1e30T"})
    EXPECT_FALSE(parse_byte_size(bad, b)) << bad;
  EXPECT_GT(available_memory_bytes(), 0u);  // /proc/meminfo on Linux
}

// A square frame of `size` pixels at 16 spp rendered with --stats, and the estimate of the same
// frame: the measured peak RSS against the model.
struct MeasuredFrame {
  bool rendered = false;
  double peak = 0;
  int motion_keys = 0;
  FrameMemoryEstimate estimate;
};

class LimitsCommand : public test::CommandTest {
 protected:
  MeasuredFrame render_and_estimate(const std::string& path, int size) {
    MeasuredFrame f;
    const std::string resolution = std::to_string(size) + "x" + std::to_string(size);
    f.rendered = reyes("render " + path + " -q --resolution " + resolution + " --spp 16 -o " +
                       (dir_ / "f.exr").string() + " --stats " + (dir_ / "f.json").string()) == 0;
    if (!f.rendered) return f;
    nlohmann::json stats;
    std::ifstream(dir_ / "f.json") >> stats;
    f.peak = stats["peak_rss_bytes"].get<double>();
    Scene scene = parse_rib_file(path);
    scene.options.xres = scene.options.yres = size;
    scene.options.pixel_samples_x = scene.options.pixel_samples_y = 4;
    update_camera(scene.options);
    f.motion_keys = frame_motion(scene).keys.count;
    f.estimate = estimate_frame_memory(scene, RenderSettings{});
    return f;
  }
};

TEST_F(LimitsCommand, HugeFormatExits71AtOnceWithNothingWritten) {
  std::ofstream(dir_ / "big.rib") << kBigFormat;
  const fs::path out = dir_ / "new_dir" / "big.exr";
  EXPECT_EQ(reyes("render " + (dir_ / "big.rib").string() + " -o " + out.string() + " --dump " +
                  (dir_ / "dump").string()),
            kExitOutOfMemory);
  EXPECT_NE(err().find("needs an estimated"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(dir_ / "new_dir"));  // not even the directory
  EXPECT_FALSE(fs::exists(dir_ / "dump"));
  EXPECT_EQ(err().find("bound/split"), std::string::npos) << "rendering started: " << err();
}

TEST_F(LimitsCommand, PeakMemoryStaysWithinTheEstimate) {
  // The estimate is a model of what the renderer allocates: check it against the kernel's
  // peak RSS of a 1024 x 1024 x 16 spp frame (bucket rows: 48 rows of samples, 21 MiB; the
  // image, 24 MiB; the grids, about 224 MiB).
  const std::string teapot = std::string(REYES_FIXTURES_DIR) + "/teapot.rib";
  const MeasuredFrame f = render_and_estimate(teapot, 1024);
  ASSERT_TRUE(f.rendered) << err();
  const FrameMemoryEstimate& e = f.estimate;
  const double peak = f.peak;
  const double process_baseline = 150.0 * (1 << 20);  // code, libraries, the parsed scene
  EXPECT_LT(peak, e.total() + process_baseline) << e.describe();
  EXPECT_GT(peak, e.sample_buffers + e.image) << e.describe();  // the exact terms
  // And --max-memory below the estimate refuses the same frame.
  EXPECT_EQ(reyes("render " + teapot + " -q --resolution 1024x1024 --spp 16 --max-memory 256M -o " +
                  (dir_ / "u.exr").string()),
            kExitOutOfMemory);
  EXPECT_NE(err().find("256 MiB (--max-memory)"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(dir_ / "u.exr"));
}

// The estimate against the measured peak on static, moving (2, 3 and 4 motion keys) and
// displaced frames: above the measurement (the process's own code and libraries included), at
// most kEstimateFactor times it, and never below the exact terms (sample buffers and image).
TEST_F(LimitsCommand, EstimateBoundsThePeakOfStaticMovingAndDisplacedFrames) {
#if defined(__SANITIZE_ADDRESS__) || REYES_HAS_ADDRESS_SANITIZER
  GTEST_SKIP() << "under AddressSanitizer the peak RSS holds its shadow memory, redzones and "
                  "quarantine, not what the renderer allocates";
#endif
  // How far above the peak the estimate may be (measured: 1.29x-1.52x; docs/reliability.md).
  constexpr double kEstimateFactor = 2.0;

  // mb_spin's four keys made three (0, 18 and 36 degrees).
  std::string three = test::read_text(std::string(REYES_FIXTURES_DIR) + "/mb_spin.rib");
  const std::string four_keys =
      "MotionBegin [0 0.333333 0.666667 1]\n      Rotate 0 0 0 1\n      Rotate 12 0 0 1\n"
      "      Rotate 24 0 0 1\n      Rotate 36 0 0 1\n";
  ASSERT_NE(three.find(four_keys), std::string::npos);
  three.replace(three.find(four_keys), four_keys.size(),
                "MotionBegin [0 0.5 1]\n      Rotate 0 0 0 1\n      Rotate 18 0 0 1\n"
                "      Rotate 36 0 0 1\n");
  std::ofstream(dir_ / "mb_spin3.rib") << three;
  const std::vector<std::pair<std::string, int>> frames = {
      {std::string(REYES_FIXTURES_DIR) + "/teapot.rib", 1},
      {std::string(REYES_FIXTURES_DIR) + "/mb_translate.rib", 2},
      {(dir_ / "mb_spin3.rib").string(), 3},
      {std::string(REYES_FIXTURES_DIR) + "/mb_spin.rib", 4},
      {std::string(REYES_FIXTURES_DIR) + "/displaced_teapot.rib", 1},
  };
  for (const auto& [path, keys] : frames) {
    SCOPED_TRACE(path);
    const MeasuredFrame f = render_and_estimate(path, 512);
    ASSERT_TRUE(f.rendered) << err();
    EXPECT_EQ(f.motion_keys, keys);
    const FrameMemoryEstimate& e = f.estimate;
    const double peak = f.peak;
    std::printf("[memory] %s: %d key(s), peak %.0f MiB, estimate %.0f MiB (%s)\n",
                std::filesystem::path(path).filename().c_str(), keys, peak / (1 << 20),
                e.total() / (1 << 20), e.describe().c_str());
    EXPECT_LT(peak, e.total()) << e.describe();
    EXPECT_LT(e.total(), kEstimateFactor * peak) << e.describe();
    EXPECT_GT(peak, e.sample_buffers + e.image) << e.describe();
  }
}

}  // namespace
}  // namespace reyes
