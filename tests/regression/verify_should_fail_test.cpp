// `reyes verify` must fail when a render is wrong, check by check: run_verify is handed a
// renderer with a planted fault (the verification library takes its renderer as an argument),
// and each fault must fail the check that exists for it, with the others saying what they see.
// Also the reference rules: a reference of other settings fails, none skips with a hint that
// writes only this settings' file, and --write-reference keeps references of other settings.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "render_cli.h"
#include "reyes/compare/verify.h"
#include "reyes/cpu/cpu_renderer.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;

namespace reyes {
namespace {

std::string fixture(const std::string& name) {
  return std::string(REYES_FIXTURES_DIR) + "/" + name + ".rib";
}

struct Outcome {
  Report report;
  std::map<std::string, Verdict> verdict;  // by check name
};

// Verifies fixture `name` at 64x64, 4 spp (CPU, or CPU and a "gpu" that `render` also serves)
// with `render` as the renderer and references from `ref_dir`.
Outcome verify_with(const test::ScratchDir& dir, const std::string& name,
                    const VerifyRenderer& render, bool both = false, bool drift = false) {
  RenderCliOptions o;
  o.resolution = "64x64";
  o.spp = 4;
  o.quiet = true;
  const Scene scene = load_scene(fixture(name), o);
  VerifyOptions opt;
  opt.scene_path = fixture(name);
  opt.report_dir = dir.file("report");
  opt.ref_dir = dir.file("refs");  // empty: the image check skips, as for a scene without one
  opt.reference_tag = "64x64_spp4";
  opt.drift = drift;
  opt.physical = false;
  opt.quiet = true;
  opt.renders = {render_settings_for(o, Backend::kCpu)};
  if (both) {
    RenderSettings gpu = opt.renders[0];
    gpu.backend = Backend::kGpu;
    opt.renders.push_back(gpu);
  }
  Outcome r;
  r.report = run_verify(scene, opt, render);
  for (const ReportCheck& c : r.report.checks) r.verdict[c.name] = c.verdict;
  return r;
}

FrameOutput honest(const Scene& scene, const RenderSettings& s) {
  RenderSettings cpu = s;
  cpu.backend = Backend::kCpu;
  FrameOutput f = render_cpu(scene, cpu);
  f.stages.info.backend = backend_name(s.backend);
  return f;
}

TEST(VerifyShouldFail, HonestRenderPasses) {
  const test::ScratchDir dir;
  const Outcome r = verify_with(dir, "sphere", honest, true, true);
  EXPECT_EQ(r.report.verdict(), Verdict::kPass);
  EXPECT_EQ(r.verdict.at("expectations (cpu)"), Verdict::kPass);
  EXPECT_EQ(r.verdict.at("dump-diff (cpu vs gpu)"), Verdict::kPass);
  EXPECT_EQ(r.verdict.at("float vs double drift (cpu)"), Verdict::kPass);
}

// The case: an eye_split render that loses all its geometry, with no reference image.
// The oracle has nothing to disagree with; the scene's expectations fail.
TEST(VerifyShouldFail, LostGeometryFailsTheExpectations) {
  const test::ScratchDir dir;
  const Outcome r = verify_with(dir, "eye_split", [](const Scene& scene, const RenderSettings& s) {
    Scene empty = scene;
    empty.primitives.clear();
    return honest(empty, s);
  });
  EXPECT_EQ(r.verdict.at("oracle (cpu)"), Verdict::kPass);
  EXPECT_EQ(r.verdict.at("image vs reference (cpu)"), Verdict::kSkip);
  EXPECT_EQ(r.verdict.at("expectations (cpu)"), Verdict::kFail);
  EXPECT_EQ(r.report.verdict(), Verdict::kFail);
}

// Half the sphere lost (its upper patches): the silhouette disc is no longer covered.
TEST(VerifyShouldFail, LostPatchesFailTheExpectations) {
  const test::ScratchDir dir;
  const Outcome r = verify_with(dir, "sphere", [](const Scene& scene, const RenderSettings& s) {
    Scene half = scene;
    half.primitives.resize(4);
    return honest(half, s);
  });
  EXPECT_EQ(r.verdict.at("oracle (cpu)"), Verdict::kPass);
  EXPECT_EQ(r.verdict.at("expectations (cpu)"), Verdict::kFail);
}

// A row of samples lost after rasterization (the stage data and the image disagree with the
// micropolygons): the oracle fails.
TEST(VerifyShouldFail, DroppedSamplesFailTheOracle) {
  const test::ScratchDir dir;
  const Outcome r = verify_with(dir, "flat_patch", [](const Scene& scene, const RenderSettings& s) {
    FrameOutput f = honest(scene, s);
    const size_t row = size_t(f.stages.info.width) * size_t(f.stages.info.sampler.spp());
    for (size_t i = 32 * row; i < 33 * row; ++i) {
      f.stages.samples[i].key = kEmptyKey;
      f.stages.samples[i].grid = f.stages.samples[i].mp = ~0u;
    }
    return f;
  });
  EXPECT_EQ(r.verdict.at("oracle (cpu)"), Verdict::kFail);
}

// A "gpu" whose shaded colour differs at one vertex: dump-diff between the backends fails.
TEST(VerifyShouldFail, BackendsThatDifferFailTheDumpDiff) {
  const test::ScratchDir dir;
  const Outcome r = verify_with(
      dir, "sphere",
      [](const Scene& scene, const RenderSettings& s) {
        FrameOutput f = honest(scene, s);
        if (s.backend == Backend::kGpu) f.stages.Ci[30] += 0.01f;
        return f;
      },
      true);
  EXPECT_EQ(r.verdict.at("dump-diff (cpu vs gpu)"), Verdict::kFail);
}

// A double-precision render 10% brighter than the float one: the drift check fails.
TEST(VerifyShouldFail, FloatDoubleDisagreementFailsTheDrift) {
  const test::ScratchDir dir;
  const Outcome r = verify_with(
      dir, "sphere",
      [](const Scene& scene, const RenderSettings& s) {
        FrameOutput f = honest(scene, s);
        if (s.precision == Precision::kDouble)
          for (float& v : f.image.data) v *= 1.1f;
        return f;
      },
      false, true);
  EXPECT_EQ(r.verdict.at("float vs double drift (cpu)"), Verdict::kFail);
}

int run(const std::string& args) {
  const int rc = std::system((std::string(REYES_BIN) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// References are per settings: --write-reference writes <stem>@<tag>.exr and .json only, the
// reference of another resolution stays byte for byte; a reference whose JSON records other
// settings fails; a missing one skips, naming the command that makes exactly that file.
TEST(VerifyShouldFail, ReferencesArePerSettings) {
  const test::ScratchDir dir;
  const std::string refs = dir.file("refs"), scene = fixture("sphere");
  const std::string common = " --backend cpu -q --no-drift --no-physical --ref-dir " + refs;
  ASSERT_EQ(run("verify " + scene + " --resolution 48x48 --spp 4" + common + " --write-reference" +
                " --report " + dir.file("r1")),
            0);
  const std::string other = refs + "/sphere@48x48_spp4.exr";
  ASSERT_TRUE(fs::exists(other));
  ASSERT_TRUE(fs::exists(refs + "/sphere@48x48_spp4.json"));
  const std::string before = slurp(other);
  // No reference at 64x64: skipped, and the hint writes the 64x64 one.
  ASSERT_EQ(run("verify " + scene + " --resolution 64x64 --spp 4" + common + " --report " +
                dir.file("r2")),
            0);
  const std::string report = slurp(dir.file("r2") + "/report.json");
  EXPECT_NE(report.find("no reference image"), std::string::npos);
  EXPECT_NE(report.find("--resolution 64x64 --spp 4 --backend cpu --write-reference"),
            std::string::npos);
  ASSERT_EQ(run("verify " + scene + " --resolution 64x64 --spp 4" + common + " --write-reference" +
                " --report " + dir.file("r3")),
            0);
  EXPECT_TRUE(fs::exists(refs + "/sphere@64x64_spp4.exr"));
  EXPECT_EQ(slurp(other), before) << "a reference of another resolution was rewritten";
  // A reference whose JSON records other settings fails.
  fs::copy_file(refs + "/sphere@48x48_spp4.json", refs + "/sphere@64x64_spp4.json",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(run("verify " + scene + " --resolution 64x64 --spp 4" + common + " --report " +
                dir.file("r4")),
            2);
  EXPECT_NE(slurp(dir.file("r4") + "/report.json").find("was made with other settings"),
            std::string::npos);
}

}  // namespace
}  // namespace reyes
