// Output paths, one rule in every command: the format follows the extension (or is refused
// before rendering), parent directories are created, and an unwritable place is found before
// the work, not after it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "command_fixture.h"
#include "reyes/compare/exit_codes.h"
#include "reyes/io/image_io.h"

namespace fs = std::filesystem;

namespace reyes {
namespace {

class OutputPaths : public test::CommandTest {
 protected:
  void SetUp() override {
    CommandTest::SetUp();
    std::ofstream(dir_ / "file") << "a regular file";
  }
};

TEST_F(OutputPaths, PngOutputIsAPngWithAlpha) {
  ASSERT_EQ(reyes("render " + fixture("flat_patch.rib") + " -q -o " + path("out.png")), 0) << err();
  std::ifstream in(dir_ / "out.png", std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::memcmp(magic, "\x89PNG\r\n\x1a\n", 8), 0) << "not PNG bytes";
  in.seekg(25);  // IHDR colour type: 6 = RGBA
  EXPECT_EQ(in.get(), 6);
  EXPECT_THROW(read_exr(path("out.png")), ImageError);
  // What a PNG cannot hold is refused before rendering.
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " --half -o " + path("h.png")),
            kExitUsage);
  EXPECT_EQ(err().find("bound/split"), std::string::npos) << err();
}

TEST_F(OutputPaths, UnsupportedExtensionsAreRefusedBeforeRendering) {
  for (const char* bad : {"out.tif", "out.jpg", "out"}) {
    EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -o " + path(bad)), kExitUsage) << bad;
    EXPECT_NE(err().find("unsupported output format"), std::string::npos) << err();
    EXPECT_EQ(err().find("bound/split"), std::string::npos) << "rendered first: " << err();
    EXPECT_FALSE(fs::exists(dir_ / bad));
  }
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -q -o " + path("a.exr") + " --png " +
                  path("a.exr")),
            kExitUsage);
}

TEST_F(OutputPaths, ParentDirectoriesAreCreatedTheSameWayByEveryCommand) {
  ASSERT_EQ(reyes("render " + fixture("flat_patch.rib") + " -q -o " + path("new/deep/a.exr") +
                  " --stats " + path("stats/s.json") + " --dump " + path("dumps/d")),
            0)
      << err();
  EXPECT_TRUE(fs::exists(dir_ / "new/deep/a.exr"));
  EXPECT_TRUE(fs::exists(dir_ / "stats/s.json"));
  EXPECT_TRUE(fs::exists(dir_ / "dumps/d/info.json"));
  EXPECT_EQ(reyes("diff " + path("new/deep/a.exr") + " " + path("new/deep/a.exr") + " -q --json " +
                  path("diff/j.json") + " --heatmap " + path("diff/h.png")),
            0)
      << err();
  EXPECT_TRUE(fs::exists(dir_ / "diff/j.json"));
  EXPECT_EQ(reyes("oracle " + path("dumps/d") + " -q --json " + path("oracle/o.json")), 0) << err();
  EXPECT_TRUE(fs::exists(dir_ / "oracle/o.json"));
  EXPECT_EQ(reyes("dump-diff " + path("dumps/d") + " " + path("dumps/d") + " -q --json " +
                  path("dd/j.json")),
            0)
      << err();
  EXPECT_TRUE(fs::exists(dir_ / "dd/j.json"));
}

TEST_F(OutputPaths, AnUnwritablePlaceIsFoundBeforeRendering) {
  // Below a regular file no directory can be made: exit 73 before any work, whatever output.
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -o " + path("file/a.exr")),
            kExitCannotWrite);
  EXPECT_EQ(err().find("bound/split"), std::string::npos) << "rendered first: " << err();
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -q -o " + path("a.exr") + " --dump " +
                  path("file/d")),
            kExitCannotWrite);
  EXPECT_FALSE(fs::exists(dir_ / "a.exr"));
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -o " + path("a.exr") + " --stats " +
                  path("file/s.json")),
            kExitCannotWrite);
  EXPECT_EQ(reyes("verify " + fixture("flat_patch.rib") + " -q --no-drift --report " +
                  path("file/report")),
            kExitCannotWrite);
  EXPECT_EQ(err().find("[verify] rendering"), std::string::npos) << err();
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -o " + path("file")),
            kExitUsage);  // no extension
  fs::create_directories(dir_ / "adir.exr");
  EXPECT_EQ(reyes("render " + fixture("flat_patch.rib") + " -o " + path("adir.exr")),
            kExitCannotWrite);
}

}  // namespace
}  // namespace reyes
