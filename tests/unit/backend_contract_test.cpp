// The backend contract: one render entry point, settings a backend does not honour refused
// (never ignored), and the exit-code table every command follows (a typo never looks like a
// verdict).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "reyes/backend/render.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/frame/frame_setup.h"
#include "test_scenes.h"

namespace reyes {
namespace {

namespace fs = std::filesystem;

TEST(BackendContract, GpuRefusesDoublePrecisionAndCpuThreads) {
  const Scene scene = test::wavy_scene(32, 32, 2);
  RenderSettings s;
  s.backend = Backend::kGpu;
  s.precision = Precision::kDouble;
  EXPECT_THROW(render_frame(scene, s), SettingRefused);
  s.precision = Precision::kFloat;
  s.threads = 2;
  EXPECT_THROW(render_frame(scene, s), SettingRefused);
  s.threads = 0;
  s.gpu.megakernel_min_blocks = 3;
  EXPECT_THROW(check_settings(s), SettingRefused);
  s.gpu.megakernel_min_blocks = 2;
  s.gpu.schedule = GpuSchedule::kMultipass;
  EXPECT_THROW(check_settings(s), SettingRefused);
}

TEST(BackendContract, CpuRefusesGpuSettings) {
  const Scene scene = test::wavy_scene(32, 32, 2);
  RenderSettings s;
  s.gpu.resolve = GpuResolve::kRaster;
  EXPECT_THROW(render_frame(scene, s), SettingRefused);
  s.gpu = GpuSettings{};
  const FrameOutput out = render_frame(scene, s);
  EXPECT_EQ(out.image.metadata.at("reyes:backend"), "cpu");
  EXPECT_EQ(out.stats.frame_ms, out.stats.total_ms);
}

TEST(BackendContract, MovingScenesRefuseWhatTheyCannotUse) {
  Scene scene = test::wavy_scene(32, 32, 2);
  scene.options.fstop = 2;  // a lens: sampling is 3D
  scene.options.focal_length = 1;
  scene.options.focal_distance = 5;
  update_camera(scene.options);
  RenderSettings s;
  s.rasterizer = Rasterizer::kNearest;
  EXPECT_THROW(check_settings(scene, s), SettingRefused);
  s.rasterizer = Rasterizer::kBoundingBox;
  s.backend = Backend::kGpu;
  s.gpu.megakernel_min_blocks = 2;
  try {
    check_settings(scene, s);
    FAIL() << "min blocks 2 accepted for a frame with depth of field";
  } catch (const SettingRefused& e) {
    EXPECT_NE(std::string(e.what()).find("--gpu-min-blocks 2"), std::string::npos) << e.what();
  }
  scene.options.fstop = 0;  // a pinhole again: every variant is there
  update_camera(scene.options);
  EXPECT_NO_THROW(check_settings(scene, s));
}

TEST(BackendContract, UnavailableGpuIsReportedNotRendered) {
  std::string reason;
  if (backend_available(Backend::kGpu, &reason)) GTEST_SKIP() << "a GPU is present";
  EXPECT_FALSE(reason.empty());
  RenderSettings s;
  s.backend = Backend::kGpu;
  EXPECT_THROW(render_frame(test::wavy_scene(16, 16, 1), s), BackendUnavailable);
}

class ExitCodes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("reyes_exit_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int reyes(const std::string& args) {
    const std::string cmd = std::string(REYES_BIN) + " " + args + " > " +
                            (dir_ / "out.txt").string() + " 2> " + (dir_ / "err.txt").string();
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  std::string read(const std::string& name) {
    std::ifstream in(dir_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string flat() { return std::string(REYES_FIXTURES_DIR) + "/flat_patch.rib"; }
  fs::path dir_;
};

TEST_F(ExitCodes, UsageErrorsNeverShareACodeWithAVerdict) {
  // A mistyped option of every command that also returns verdicts.
  for (const char* cmd : {"diff a.exr b.exr", "dump-diff a b", "oracle a", "verify x.rib"})
    EXPECT_EQ(reyes(std::string(cmd) + " --no-such-option"), kExitUsage) << cmd;
  EXPECT_EQ(reyes("render " + flat() + " --backend gpu --precision double -o " +
                  (dir_ / "x.exr").string()),
            kExitUsage)
      << read("err.txt");
  EXPECT_NE(read("err.txt").find("--precision double"), std::string::npos) << read("err.txt");
  EXPECT_EQ(reyes("render " + flat() + " --gpu-resolve raster -o " + (dir_ / "x.exr").string()),
            kExitUsage);
  EXPECT_NE(read("err.txt").find("--gpu-"), std::string::npos) << read("err.txt");
  EXPECT_FALSE(fs::exists(dir_ / "x.exr"));
}

TEST_F(ExitCodes, GpuMemoryLimitIsASizeAndAGpuSetting) {
  const std::string out = " -q -o " + (dir_ / "x.exr").string();
  EXPECT_EQ(reyes("render " + flat() + " --gpu-max-memory 1G" + out), kExitUsage);
  EXPECT_NE(read("err.txt").find("--gpu-"), std::string::npos) << read("err.txt");
  // A size that is not one is refused whatever the machine has (before the backend is asked).
  EXPECT_EQ(reyes("render " + flat() + " --backend gpu --gpu-max-memory lots" + out), kExitUsage)
      << read("err.txt");
  EXPECT_NE(read("err.txt").find("--gpu-max-memory: 'lots' is not a memory size"),
            std::string::npos)
      << read("err.txt");
  EXPECT_FALSE(fs::exists(dir_ / "x.exr"));
  // The option is in --help; the fault-injection test hook is not.
  EXPECT_EQ(reyes("render --help"), kExitOk);
  EXPECT_NE(read("out.txt").find("--gpu-max-memory"), std::string::npos);
  EXPECT_EQ(read("out.txt").find("--gpu-inject-fault"), std::string::npos);
}

TEST_F(ExitCodes, GpuBandRowsIsACountAndAGpuSetting) {
  const std::string out = " -q -o " + (dir_ / "x.exr").string();
  EXPECT_EQ(reyes("render " + flat() + " --gpu-band-rows 8" + out), kExitUsage);
  EXPECT_NE(read("err.txt").find("--gpu-"), std::string::npos) << read("err.txt");
  EXPECT_EQ(reyes("render " + flat() + " --backend gpu --gpu-band-rows -3" + out), kExitUsage);
  EXPECT_FALSE(fs::exists(dir_ / "x.exr"));
  EXPECT_EQ(reyes("render --help"), kExitOk);
  EXPECT_NE(read("out.txt").find("--gpu-band-rows"), std::string::npos);
  // The setting is part of the GPU's settings text (EXR metadata, --stats).
  GpuSettings g;
  g.band_rows = 12;
  EXPECT_NE(gpu_settings_text(g).find("band_rows=12"), std::string::npos);
  EXPECT_EQ(gpu_settings_text(GpuSettings{}).find("band_rows"), std::string::npos);
}

TEST_F(ExitCodes, UnknownCommandNamesTheNearest) {
  EXPECT_EQ(reyes("rendr " + flat()), kExitUsage);
  EXPECT_NE(read("err.txt").find("did you mean 'render'"), std::string::npos) << read("err.txt");
  EXPECT_EQ(reyes("dumpdiff a b"), kExitUsage);
  EXPECT_NE(read("err.txt").find("'dump-diff'"), std::string::npos) << read("err.txt");
}

TEST_F(ExitCodes, VersionAndHelpPrintTheTable) {
  EXPECT_EQ(reyes("--version"), kExitOk);
  EXPECT_NE(read("out.txt").find("reyes 0."), std::string::npos) << read("out.txt");
  EXPECT_EQ(reyes("--help"), kExitOk);
  for (const char* code : {" 64 ", " 65 ", " 66 ", " 69 ", " 70 ", " 71 ", " 73 "})
    EXPECT_NE(read("out.txt").find(code), std::string::npos) << code;
  EXPECT_EQ(reyes("render --help"), kExitOk);
  EXPECT_NE(read("out.txt").find("--gpu-resolve"), std::string::npos);
}

}  // namespace
}  // namespace reyes
