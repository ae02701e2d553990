// The CPU reference is the same program for any thread count: `reyes render` with 1, 2, 7 and
// 16 threads writes byte-identical files, the image sampled by bucket rows (a render without
// stage data) and every dump file (a render that keeps its stages samples the whole frame), for
// a static frame whose Sides 1 grids are culled and compacted, a frame with more bucket rows
// than threads, a moving one and a displaced one.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "process_helpers.h"
#include "scratch_dir.h"

namespace reyes {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* fixture;
  const char* resolution;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.fixture;
}

class ThreadCount : public ::testing::TestWithParam<Case> {};

TEST_P(ThreadCount, OneTwoSevenAndSixteenThreadsWriteIdenticalFiles) {
  const test::ScratchDir dir;
  const std::string scene = std::string(REYES_FIXTURES_DIR) + "/" + GetParam().fixture + ".rib";
  const std::string settings =
      std::string(" --resolution ") + GetParam().resolution + " --spp 4 -q";
  for (int threads : {1, 2, 7, 16}) {
    const std::string t = std::to_string(threads);
    ASSERT_EQ(
        test::run_command(std::string(REYES_BIN) + " render " + scene + settings + " --threads " +
                          t + " -o " + dir.file("rows" + t + ".exr") + " 2> /dev/null"),
        0);
    ASSERT_EQ(test::run_command(std::string(REYES_BIN) + " render " + scene + settings +
                                " --threads " + t + " -o " + dir.file("whole" + t + ".exr") +
                                " --dump " + dir.file("dump" + t) + " 2> /dev/null"),
              0);
    if (threads == 1) continue;
    EXPECT_EQ(test::read_text(dir.file("rows" + t + ".exr")),
              test::read_text(dir.file("rows1.exr")))
        << t << " threads: the bucket-row image differs";
    EXPECT_EQ(test::read_text(dir.file("whole" + t + ".exr")),
              test::read_text(dir.file("whole1.exr")))
        << t << " threads: the whole-frame image differs";
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(dir.file("dump1"))) {
      const std::string name = entry.path().filename().string();
      EXPECT_EQ(test::read_text(dir.file("dump" + t + "/" + name)),
                test::read_text(entry.path().string()))
          << t << " threads: dump file " << name << " differs";
      ++files;
    }
    EXPECT_GE(files, 5u) << "leaves, grids, shaded, samples, info";
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, ThreadCount,
                         ::testing::Values(Case{"polygon_mesh", "256x256"},
                                           Case{"teapot", "480x270"}, Case{"mb_spin", "256x256"},
                                           Case{"displaced_teapot", "256x256"}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.fixture);
                         });

}  // namespace
}  // namespace reyes
