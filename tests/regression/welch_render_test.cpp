// T4 statistical comparison on real renders: two seeds of the same scene agree; a planted 1%
// brightness bias (Exposure 1.01) is flagged.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "scratch_dir.h"

namespace fs = std::filesystem;

namespace {

int run(const std::string& args) {
  int rc = std::system((std::string(REYES_BIN) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(WelchOnRenders, TwoSeedsPassAndAOnePercentBiasFails) {
  const reyes::test::ScratchDir scratch;
  const fs::path dir = scratch.path();
  const std::string teapot = std::string(REYES_FIXTURES_DIR) + "/teapot.rib";
  const std::string common = " --resolution 96x96 --spp 16 --moments -q ";
  ASSERT_EQ(run("render " + teapot + common + "--seed 1 -o " + (dir / "a.exr").string()), 0);
  ASSERT_EQ(run("render " + teapot + common + "--seed 2 -o " + (dir / "b.exr").string()), 0);
  {
    std::ofstream rib(dir / "brighter.rib");
    rib << "Exposure 1.01 1\nReadArchive \"" << teapot << "\"\n";
  }
  ASSERT_EQ(run("render " + (dir / "brighter.rib").string() + common + "--seed 3 -o " +
                (dir / "c.exr").string()),
            0);
  EXPECT_EQ(run("diff --welch " + (dir / "a.exr").string() + " " + (dir / "b.exr").string()), 0);
  EXPECT_EQ(run("diff --welch " + (dir / "c.exr").string() + " " + (dir / "a.exr").string()), 2);
}

}  // namespace
