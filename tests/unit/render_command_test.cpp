// `reyes render` as a user runs it: outputs, bad input, determinism across --threads, float vs
// double, and that existing outputs survive failures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "reyes/compare/exit_codes.h"
#include "reyes/compare/image_metrics.h"
#include "reyes/io/image_io.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;

namespace reyes {
namespace {

class RenderCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = std::make_unique<test::ScratchDir>();
    dir_ = scratch_->path();
  }
  void TearDown() override { scratch_.reset(); }
  int reyes(const std::string& args) {
    std::string cmd = std::string(REYES_BIN) + " " + args + " > " + (dir_ / "out.txt").string() +
                      " 2> " + (dir_ / "err.txt").string();
    int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  std::string read(const std::string& name) {
    std::ifstream in(dir_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string path(const std::string& name) { return (dir_ / name).string(); }
  std::string teapot() { return std::string(REYES_FIXTURES_DIR) + "/teapot.rib"; }
  std::unique_ptr<test::ScratchDir> scratch_;
  fs::path dir_;
};

TEST_F(RenderCommand, WritesA512RgbaZExrOfTheTeapot) {
  ASSERT_EQ(
      reyes("render " + teapot() + " -o " + path("t.exr") + " --png " + path("t.png") + " -q"), 0)
      << read("err.txt");
  Image img = read_exr(path("t.exr"));
  EXPECT_EQ(img.width, 512);
  EXPECT_EQ(img.height, 512);
  for (const char* c : {"R", "G", "B", "A", "Z"}) EXPECT_GE(img.channel_index(c), 0) << c;
  EXPECT_TRUE(fs::file_size(path("t.png")) > 1000);
  double alpha = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) alpha += img.at(x, y, img.channel_index("A"));
  EXPECT_GT(alpha, 0.1 * 512 * 512);  // the teapot fills a good part of the frame
}

TEST_F(RenderCommand, ThreadCountDoesNotChangeAPixel) {
  ASSERT_EQ(
      reyes("render " + teapot() + " --resolution 160x120 -o " + path("a.exr") + " --threads 1 -q"),
      0);
  ASSERT_EQ(
      reyes("render " + teapot() + " --resolution 160x120 -o " + path("b.exr") + " --threads 2 -q"),
      0);
  Image a = read_exr(path("a.exr")), b = read_exr(path("b.exr"));
  ASSERT_EQ(a.data.size(), b.data.size());
  EXPECT_EQ(a.data, b.data);
}

TEST_F(RenderCommand, DoublePrecisionDiffersFromFloatByABoundedAmount) {
  ASSERT_EQ(reyes("render " + teapot() + " --resolution 256x256 -o " + path("f.exr") + " -q"), 0);
  ASSERT_EQ(reyes("render " + teapot() + " --resolution 256x256 --precision double -o " +
                  path("d.exr") + " -q"),
            0);
  DiffThresholds t;
  t.fail = 0.05;  // one of 4 samples flipping at a silhouette moves a pixel by < 0.25 * colour
  t.fail_percent = 0.5;
  DiffResult r = compare(read_exr(path("f.exr")), read_exr(path("d.exr")), t);
  EXPECT_LT(r.mean_abs_error, 1e-3);
  EXPECT_LT(r.max_abs_error, 0.3);
  EXPECT_NE(r.verdict, DiffVerdict::kFail) << format_summary(r);
}

TEST_F(RenderCommand, BadInputExitsWithItsCodeAndLeavesTheOutputUntouched) {
  {
    std::ofstream out(path("keep.exr"));
    out << "precious";
  }
  {
    std::ofstream rib(path("bad.rib"));
    rib << "WorldBegin\nPatch \"bicubic\" \"P\" [0 0 0 1 0 0]\nWorldEnd\n";
  }
  EXPECT_EQ(reyes("render " + path("bad.rib") + " -o " + path("keep.exr")), kExitBadInput);
  EXPECT_NE(read("err.txt").find("bad.rib:2:"), std::string::npos) << read("err.txt");
  EXPECT_EQ(read("keep.exr"), "precious");
  EXPECT_EQ(reyes("render " + path("missing.rib") + " -o " + path("keep.exr")), kExitNoInput);
  EXPECT_EQ(read("keep.exr"), "precious");
}

TEST_F(RenderCommand, RejectsBadOptionsClearly) {
  EXPECT_EQ(reyes("render " + teapot() + " --resolution 12by7 -o " + path("x.exr")), kExitUsage);
  EXPECT_NE(read("err.txt").find("--resolution"), std::string::npos);
  EXPECT_EQ(reyes("render " + teapot() + " --raster fancy -o " + path("x.exr")), kExitUsage);
  EXPECT_EQ(reyes("render " + teapot() + " --no-such-flag -o " + path("x.exr")), kExitUsage);
  EXPECT_FALSE(fs::exists(path("x.exr")));
}

TEST_F(RenderCommand, HelpExplainsEveryOption) {
  ASSERT_EQ(reyes("render --help"), 0);
  std::string help = read("out.txt");
  for (const char* opt :
       {"--output", "--png", "--backend", "--threads", "--precision", "--resolution", "--spp",
        "--shading-rate", "--raster", "--seed", "--dump", "--stats", "--quiet", "--moments"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  ASSERT_EQ(reyes("--help"), 0);
  EXPECT_NE(read("out.txt").find("render"), std::string::npos);
}

TEST_F(RenderCommand, DumpAndStatsDoNotChangeTheImage) {
  ASSERT_EQ(reyes("render " + teapot() + " --resolution 128x128 -o " + path("plain.exr") + " -q"),
            0);
  ASSERT_EQ(reyes("render " + teapot() + " --resolution 128x128 -o " + path("dumped.exr") +
                  " --dump " + path("dump") + " --stats " + path("stats.json") + " -q"),
            0);
  EXPECT_EQ(read_exr(path("plain.exr")).data, read_exr(path("dumped.exr")).data);
  for (const char* f :
       {"info.json", "leaves.rdump", "grids.rdump", "shaded.rdump", "samples.rdump"})
    EXPECT_TRUE(fs::exists(dir_ / "dump" / f)) << f;
  EXPECT_NE(read("stats.json").find("micropolygons"), std::string::npos);
}

}  // namespace
}  // namespace reyes
