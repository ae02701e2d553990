// `reyes sweep --scheduler slurm` and `reyes verify --scheduler slurm` end to end against a
// single-node Slurm (munged, slurmctld, slurmd) that the test starts in a scratch folder with
// scripts/slurm-single-node and stops when it ends. Skipped, with the reason, where it cannot
// start (no slurm-wlm/munge installed, not root).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "process_helpers.h"

namespace fs = std::filesystem;
using reyes::test::count_of;
using reyes::test::read_text;
using reyes::test::run_command;

namespace {

const std::string kScript = std::string(REYES_FIXTURES_DIR) + "/../scripts/slurm-single-node";

// The cluster for one test: started in the constructor, always stopped (and its folder
// removed) in the destructor. Its folder is a short one under /tmp, whatever TMPDIR is: munged
// and slurmd put Unix sockets in it, and a socket path may not pass the 108 bytes of sun_path.
struct SingleNodeSlurm {
  std::string root, dir, reason;
  bool running = false;
  SingleNodeSlurm() {
    root = "/tmp/reyes-slurm.XXXXXX";
    if (!mkdtemp(root.data())) {
      reason = "cannot create a folder under /tmp";
      return;
    }
    dir = root + "/cluster";
    fs::create_directories(dir);
    const std::string log = root + "/start.log";
    running = run_command(kScript + " start " + dir + " > " + log + " 2>&1") == 0;
    if (running)
      setenv("SLURM_CONF", (dir + "/slurm.conf").c_str(), 1);
    else
      reason = read_text(log);
  }
  ~SingleNodeSlurm() {
    if (!dir.empty()) run_command(kScript + " stop " + dir + " > /dev/null 2>&1");
    unsetenv("SLURM_CONF");
    std::error_code ec;
    if (root.find("XXXXXX") == std::string::npos) fs::remove_all(root, ec);
  }
};

TEST(Slurm, SweepAndVerifyRunAsJobArrays) {
  const std::string scratch = ::testing::TempDir() + "/slurm_e2e";
  fs::remove_all(scratch);  // a previous run's points would be cached, and nothing submitted
  fs::create_directories(scratch);
  SingleNodeSlurm slurm;
  if (!slurm.running) GTEST_SKIP() << "single-node Slurm did not start: " << slurm.reason;

  // A two-by-two sweep: a reference job, a four-task array, the assembling job.
  const std::string sweep = scratch + "/sweep", log = scratch + "/sweep.log";
  ASSERT_EQ(run_command(std::string(REYES_BIN) + " sweep " + REYES_FIXTURES_DIR +
                        "/sphere.rib --resolution 32x32 --axis shading_rate=1,0.5 --axis "
                        "spp=1,4 --frames 1 --scheduler slurm --wait --report " +
                        sweep + " > " + log + " 2>&1"),
            0)
      << read_text(log) << read_text(slurm.dir + "/slurmctld.log");
  const nlohmann::json report = nlohmann::json::parse(read_text(sweep + "/report.json"));
  ASSERT_EQ(report["points"].size(), 4u);
  for (const auto& p : report["points"]) EXPECT_EQ(p["status"], "ok") << p.dump();
  // Each point was measured by its own array task: Slurm wrote the task's output file.
  for (int k = 0; k < 4; ++k) {
    const std::string out = read_text(sweep + "/slurm/point-" + std::to_string(k) + ".out");
    EXPECT_NE(out.find("[sweep 1/1]"), std::string::npos) << "task " << k << ": " << out;
  }
  EXPECT_TRUE(fs::exists(sweep + "/report.html"));
  EXPECT_NE(read_text(log).find("points array"), std::string::npos) << read_text(log);

  // Rerun: every point is cached, so only the reference check and the assembly are submitted.
  ASSERT_EQ(run_command(std::string(REYES_BIN) + " sweep " + REYES_FIXTURES_DIR +
                        "/sphere.rib --resolution 32x32 --axis shading_rate=1,0.5 --axis "
                        "spp=1,4 --frames 1 --scheduler slurm --wait --report " +
                        sweep + " > " + log + " 2>&1"),
            0)
      << read_text(log);
  EXPECT_NE(read_text(log).find("every point cached"), std::string::npos) << read_text(log);

  // verify over a list of scenes: one array task per scene, then the index.
  const std::string verify = scratch + "/verify";
  ASSERT_EQ(run_command(std::string(REYES_BIN) + " verify " + REYES_FIXTURES_DIR + "/sphere.rib " +
                        REYES_FIXTURES_DIR +
                        "/flat_patch.rib --resolution 32x32 --spp 4 --no-physical --scheduler "
                        "slurm --wait --report " +
                        verify + " > " + log + " 2>&1"),
            0)
      << read_text(log);
  const nlohmann::json index = nlohmann::json::parse(read_text(verify + "/index.json"));
  ASSERT_EQ(index["scenes"].size(), 2u);
  for (const auto& s : index["scenes"]) EXPECT_EQ(s["verdict"], "pass") << s.dump();
  EXPECT_TRUE(fs::exists(verify + "/sphere/report.html"));
  EXPECT_TRUE(fs::exists(verify + "/flat_patch/report.html"));
  EXPECT_EQ(count_of(read_text(verify + "/slurm/scene-1.out"), "verdict: pass"), 1u);
}

// Without a cluster the submission fails clearly, with the backend-unavailable status.
TEST(Slurm, NoClusterIsAClearError) {
  const std::string dir = ::testing::TempDir() + "/slurm_none";
  const std::string log = dir + ".log";
  const int rc = run_command("SLURM_CONF=/nonexistent/slurm.conf " + std::string(REYES_BIN) +
                             " sweep " + REYES_FIXTURES_DIR +
                             "/sphere.rib --resolution 16x16 --axis spp=1 --scheduler slurm "
                             "--report " +
                             dir + " > " + log + " 2>&1");
  EXPECT_EQ(rc, 69) << read_text(log);
  EXPECT_NE(read_text(log).find("SLURM_CONF"), std::string::npos) << read_text(log);
}

}  // namespace
