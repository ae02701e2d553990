// `reyes verify --backend cpu` over every fixture passes (small overrides keep it fast:
// 256x256 at 4 spp, the teapot and the motion/lens fixtures included; see
// docs/verification.md) with every check run (the physical one on static scenes):
// each fixture has its expectations (fixtures/<stem>.expect.json) and a reference at these
// settings (fixtures/ref/<stem>@256x256_spp4.exr). And it can fail.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "reyes/backend/render.h"
#include "reyes/compare/exit_codes.h"
#include "scratch_dir.h"

using namespace reyes;

namespace {

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

class VerifyFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(VerifyFixture, CpuPasses) {
  const test::ScratchDir scratch;
  const std::string dir = scratch.file("report");
  const std::string cmd = std::string(REYES_BIN) + " verify " + REYES_FIXTURES_DIR + "/" +
                          GetParam() + ".rib --backend cpu --resolution 256x256 --spp 4 -q " +
                          "--report " + dir + " > " + dir + ".log 2>&1";
  const int rc = run(cmd);
  std::ifstream in(dir + "/report.json");
  ASSERT_TRUE(in) << "no report.json";
  nlohmann::json j;
  in >> j;
  EXPECT_EQ(rc, 0) << j.dump(1).substr(0, 4000);
  EXPECT_EQ(j["verdict"], "pass");
  std::set<std::string> ran;
  for (const auto& c : j["checks"]) {
    EXPECT_NE(c["verdict"], "skip") << c["name"] << ": " << c["summary"];
    ran.insert(c["kind"].get<std::string>());
    if (c["kind"] == "oracle") {
      EXPECT_EQ(c["details"]["gated_mismatches"], 0);
    }
  }
  // The physical check traces the patches at rest with pinhole rays: static scenes only.
  const bool moving = GetParam().rfind("mb", 0) == 0 || GetParam() == "dof_row";
  for (const char* kind : {"render", "oracle", "physical", "expectations", "image", "drift"})
    if (!(moving && std::string(kind) == "physical")) {
      EXPECT_TRUE(ran.count(kind)) << kind << " did not run";
    }
  EXPECT_TRUE(std::filesystem::exists(dir + "/report.html"));
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, VerifyFixture,
    ::testing::Values("flat_patch", "shared_edge", "sphere", "eye_split", "bspline_mesh", "teapot",
                      "mb_translate", "mb_spin", "mb_camera", "dof_row", "mbdof_teapot",
                      "displaced_sphere", "heightmap_plane", "displaced_teapot", "torus",
                      "quadric_sphere", "quadrics", "nurbs_torus", "polygon_mesh", "primitives",
                      "mb_primitives", "subdiv_cube", "subdiv_shapes", "primitive_variables"));

// A reference that is another scene's image (recorded with these settings): the image check
// fails; remade with --write-reference, verify passes again.
TEST(Verify, FailsAgainstAWrongReference) {
  const test::ScratchDir scratch;
  const std::string ref = scratch.file("refs");
  const std::string bin = REYES_BIN, scene = std::string(REYES_FIXTURES_DIR) + "/flat_patch.rib";
  const std::string args = " --resolution 64x64 --spp 4 -q --no-drift --ref-dir " + ref;
  ASSERT_EQ(run(bin + " verify " + scene + args + " --write-reference --report " +
                scratch.file("made") + " > /dev/null 2>&1"),
            0);
  ASSERT_EQ(run(bin + " render " + std::string(REYES_FIXTURES_DIR) +
                "/shared_edge.rib --resolution 64x64 --spp 4 -q -o " + ref +
                "/flat_patch@64x64_spp4.exr"),
            0);
  const std::string dir = scratch.file("report");
  const int rc = run(bin + " verify " + scene + args + " --report " + dir + " > /dev/null 2>&1");
  EXPECT_EQ(rc, 2);
  std::ifstream in(dir + "/report.json");
  nlohmann::json j;
  in >> j;
  bool image_failed = false;
  for (const auto& c : j["checks"]) image_failed |= c["kind"] == "image" && c["verdict"] == "fail";
  EXPECT_TRUE(image_failed);
  ASSERT_EQ(run(bin + " verify " + scene + args + " --write-reference --report " + dir +
                " > /dev/null 2>&1"),
            0);
  EXPECT_EQ(run(bin + " verify " + scene + args + " --report " + dir + " > /dev/null 2>&1"), 0);
}

// Where the GPU backend cannot run (not built, or no device, as on CI), verify says so with
// the "unavailable" code, not a verdict: a CI log can tell a missing GPU from a regression.
TEST(Verify, GpuBackendUnavailableSaysSo) {
  std::string reason;
  if (backend_available(Backend::kGpu, &reason)) GTEST_SKIP() << "a GPU is present";
  const test::ScratchDir scratch;
  const std::string log = scratch.file("verify_gpu.log");
  const int rc = run(std::string(REYES_BIN) + " verify " + REYES_FIXTURES_DIR +
                     "/flat_patch.rib --backend gpu -q --resolution 32x32 --report " +
                     scratch.file("report") + " > " + log + " 2>&1");
  EXPECT_EQ(rc, kExitUnavailable);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("--backend gpu: " + reason), std::string::npos) << text;
}

}  // namespace
