// `reyes verify` over several scenes here (the Slurm path is slurm_test.cpp): one report per
// scene in its own folder, an index with each verdict, the worst as the exit status, and a
// scene whose report is missing counted as a failure.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "process_helpers.h"
#include "reyes/compare/verify_index.h"

namespace fs = std::filesystem;
using reyes::test::read_text;
using reyes::test::run_command;

namespace {

TEST(VerifyScenes, OneReportEachAndAnIndex) {
  const std::string dir = ::testing::TempDir() + "/verify_scenes";
  fs::remove_all(dir);
  const std::string f = REYES_FIXTURES_DIR;
  // flat_patch twice: the second gets its own folder, not the first one's.
  const std::string cmd =
      std::string(REYES_BIN) + " verify " + f + "/sphere.rib " + f + "/flat_patch.rib " + f +
      "/flat_patch.rib --resolution 32x32 --spp 4 --no-physical -q --report " + dir;
  ASSERT_EQ(run_command(cmd + " > " + dir + ".log 2>&1"), 0) << read_text(dir + ".log");
  const nlohmann::json index = nlohmann::json::parse(read_text(dir + "/index.json"));
  ASSERT_EQ(index["scenes"].size(), 3u);
  EXPECT_EQ(index["scenes"][2]["report"], "flat_patch-2/report.html");
  for (const auto& s : index["scenes"]) {
    EXPECT_EQ(s["verdict"], "pass") << s.dump();
    EXPECT_TRUE(fs::exists(dir + "/" + s["report"].get<std::string>()));
  }
  EXPECT_NE(read_text(dir + "/index.html").find("sphere.rib"), std::string::npos);

  // A scene whose verify never finished: missing, and the index fails.
  fs::remove(dir + "/flat_patch-2/report.json");
  const nlohmann::json again = reyes::assemble_verify_index(dir, "test");
  EXPECT_EQ(again["scenes"][2]["verdict"], "missing");
  EXPECT_EQ(again["exit_status"], 2);
  EXPECT_EQ(run_command(std::string(REYES_BIN) + " verify --assemble-index --report " + dir +
                        " > /dev/null 2>&1"),
            2);
}

}  // namespace
