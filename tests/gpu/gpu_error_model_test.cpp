// The GPU against the CPU reference under the forward error model (docs/verification.md
// section 7): in the production build (FMA contraction on the device) every difference of
// grids and samples must lie within the sum of both sides' bounds, and the GPU's bounds must
// contain its error against the double reference; in the verification build the dumps compare
// in ULPs and agree. Every fixture and the stress family (scripts/make-stress-scenes), both
// schedules. Then perturbations planted in the GPU's dump just above its bounds must fail.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "gpu/gpu_test_support.h"
#include "render_cli.h"
#include "reyes/backend/render.h"
#include "reyes/compare/dump_diff.h"
#include "reyes/compare/error_bounds.h"

namespace reyes {
namespace {

using namespace gpu_test;
namespace fs = std::filesystem;

std::string fixtures_dir() {
  const char* dir = std::getenv("REYES_FIXTURES_DIR");
  return dir && *dir ? dir : REYES_FIXTURES_DIR;
}

// The stress family, written once per process next to the tests' scratch files.
std::string stress_dir() {
  static const std::string dir = [] {
    const fs::path out =
        fs::temp_directory_path() / ("reyes-gpu-stress-" + std::to_string(getpid()));
    const std::string script =
        (fs::path(fixtures_dir()) / ".." / "scripts" / "make-stress-scenes").string();
    if (std::system((script + " " + out.string() + " > /dev/null").c_str()) != 0)
      ADD_FAILURE() << "cannot write the stress family with " << script;
    return out.string();
  }();
  return dir;
}

struct ModelCase {
  std::string scene;  // fixture or stress scene name
  bool stress;
};

// Printed by name: the default prints the bytes (pointers), which would change the CTest
// names from run to run.
void PrintTo(const ModelCase& c, std::ostream* os) {
  *os << c.scene;
}

Scene load_case(const ModelCase& c) {
  RenderCliOptions o;
  o.quiet = true;
  o.resolution = "128x128";
  o.spp = 4;
  const std::string dir = c.stress ? stress_dir() : fixtures_dir();
  return load_scene(dir + "/" + c.scene + ".rib", o);
}

void expect_within(const DumpDiffResult& d, const std::string& what) {
  SCOPED_TRACE(what + "\n" + dump_diff_summary(d, "A", "B"));
  EXPECT_NE(d.status, DumpDiffStatus::kFail);
  if (!d.model.active) return;
  const ModelDiff& m = d.model;
  for (const ModelQuantity* q :
       {&m.P, &m.P_later, &m.raster, &m.N, &m.Ci, &m.depth, &m.sample_color})
    EXPECT_EQ(q->beyond, 0u) << "largest ratio " << q->max_ratio << " at " << q->worst;
  EXPECT_EQ(m.unexplained, 0u);
}

class GpuErrorModel : public ::testing::TestWithParam<ModelCase> {};

TEST_P(GpuErrorModel, GpuWithinTheModelOfTheReferenceAndOfDouble) {
  REYES_REQUIRE_GPU();
  const Scene scene = load_case(GetParam());
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, true);
  const FrameOutput ref = cpu_render(scene, s);
  RenderSettings sd = s;
  sd.precision = Precision::kDouble;
  const FrameOutput dbl = cpu_render(scene, sd);
  DumpDiffOptions o;
  o.scene = &scene;
  for (GpuSchedule schedule : {GpuSchedule::kMegakernel, GpuSchedule::kMultipass}) {
    SCOPED_TRACE(schedule_label(schedule));
    const FrameOutput g = gpu_render(scene, s, schedule);
    EXPECT_EQ(g.stages.info.arithmetic, gpu_verification_build() ? "strict" : "contracted");
    DumpDiffOptions oi = o;
    oi.image_a = &ref.image;
    oi.image_b = &g.image;
    const DumpDiffResult d = diff_dumps(ref.stages, g.stages, oi);
    EXPECT_EQ(d.model.active, !gpu_verification_build());
    expect_within(d, "cpu vs gpu");
    DumpDiffOptions c = o;
    c.model = DiffModel::kBound;
    c.image_a = &g.image;
    c.image_b = &dbl.image;
    const DumpDiffResult gd = diff_dumps(g.stages, dbl.stages, c);
    expect_within(gd, "gpu vs double");
    std::printf(
        "[gpu] error model %s %s: cpu vs gpu %s (P %llu of %llu differ, largest ratio "
        "P %.3g N %.3g Ci %.3g depth %.3g); gpu vs double largest ratio P %.3g N %.3g "
        "Ci %.3g depth %.3g; ill-conditioned %llu\n",
        GetParam().scene.c_str(), schedule_label(schedule), dump_diff_status_name(d.status),
        (unsigned long long)d.model.P.differ, (unsigned long long)d.model.P.compared,
        d.model.P.max_ratio, d.model.N.max_ratio, d.model.Ci.max_ratio, d.model.depth.max_ratio,
        gd.model.P.max_ratio, gd.model.N.max_ratio, gd.model.Ci.max_ratio, gd.model.depth.max_ratio,
        (unsigned long long)gd.model.ill_conditioned_vertices);
  }
}

std::vector<ModelCase> model_cases() {
  std::vector<ModelCase> out;
  for (const char* f : {"bspline_mesh",
                        "displaced_sphere",
                        "displaced_teapot",
                        "dof_row",
                        "eye_split",
                        "flat_patch",
                        "heightmap_plane",
                        "mb_camera",
                        "mb_spin",
                        "mb_translate",
                        "mbdof_teapot",
                        "shared_edge",
                        "sphere",
                        "teapot",
                        "torus",
                        "quadric_sphere",
                        "quadrics",
                        "nurbs_torus",
                        "polygon_mesh",
                        "primitives",
                        "mb_primitives",
                        "subdiv_cube",
                        "subdiv_shapes",
                        "displaced_subdiv",
                        "primitive_variables"})
    out.push_back({f, false});
  for (const char* s : {"far_1e3", "far_1e5", "far_offset_1e3", "pole", "edge_on", "scale_ratio",
                        "far_moving_dof", "domes_10k"})
    out.push_back({s, true});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Scenes, GpuErrorModel, ::testing::ValuesIn(model_cases()),
                         [](const ::testing::TestParamInfo<ModelCase>& info) {
                           return (info.param.stress ? "stress_" : "") + info.param.scene;
                         });

// Perturbations planted in the GPU's dump just above its bounds fail against the reference;
// the unperturbed dump passes (the test above).
TEST(GpuErrorModel, PerturbationsOfTheGpuDumpAboveTheBoundsFail) {
  REYES_REQUIRE_GPU();
  const Scene scene = load_case({"teapot", false});
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, true);
  const FrameOutput ref = cpu_render(scene, s);
  const FrameOutput g = gpu_render(scene, s, GpuSchedule::kMegakernel);
  const DumpBounds b = compute_bounds(g.stages, scene);
  DumpDiffOptions o;
  o.scene = &scene;
  o.model = DiffModel::kBound;
  size_t v = 0;
  while (v < b.vertex.size() && (b.vertex[v].ill || !(b.vertex[v].Ci[0] < 0.1 / 255))) ++v;
  ASSERT_LT(v, b.vertex.size());
  {  // P moved by 10 times the sum of both bounds
    StageData c = g.stages;
    c.P[v * 3] += 20 * b.vertex[v].P[0];
    const DumpDiffResult d = diff_dumps(ref.stages, c, o);
    EXPECT_EQ(d.grids.status, DumpDiffStatus::kFail);
    EXPECT_GE(d.model.P.beyond, 1u);
  }
  {  // N turned by 10 times the sum of both bounds
    StageData c = g.stages;
    const double a = 20 * b.vertex[v].normal;
    Vec3d n(c.N[v * 3], c.N[v * 3 + 1], c.N[v * 3 + 2]);
    Vec3d axis = cross(n, Vec3d(0.3, 0.5, 0.8));
    axis = axis * (1 / length(axis));
    const Vec3d t = n * std::cos(a) + cross(axis, n) * std::sin(a);
    for (int k = 0; k < 3; ++k) c.N[v * 3 + k] = t[k];
    const DumpDiffResult d = diff_dumps(ref.stages, c, o);
    EXPECT_GE(d.model.N.beyond, 1u);
  }
  {  // Ci off by one 8-bit step
    StageData c = g.stages;
    c.Ci[v * 3] += 1.0f / 255;
    const DumpDiffResult d = diff_dumps(ref.stages, c, o);
    EXPECT_GE(d.model.Ci.beyond, 1u);
  }
  {  // a sample's depth moved by 1.5 times the sum of both bounds
    StageData c = g.stages;
    const SampleBounder sb(g.stages, b, b.u);
    size_t i = 0;  // a covered sample whose winner the reference shares
    while (i < c.samples.size() &&
           (c.samples[i].key == kEmptyKey ||
            uint32_t(c.samples[i].key) != uint32_t(ref.stages.samples[i].key)))
      ++i;
    ASSERT_LT(i, c.samples.size());
    const float depth = key_depth(c.samples[i].key);
    c.samples[i].key =
        visibility_key(float(depth + 3 * sb.bound(i).depth), uint32_t(c.samples[i].key));
    const DumpDiffResult d = diff_dumps(ref.stages, c, o);
    EXPECT_EQ(d.samples.status, DumpDiffStatus::kFail);
  }
}

}  // namespace
}  // namespace reyes
