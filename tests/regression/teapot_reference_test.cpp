// T3 image regression: the teapot against its stored reference EXR (fixtures/ref/teapot.exr).
// Regenerate (after an intended change, and say why in the commit):
//   build/bin/reyes render fixtures/teapot.rib -o fixtures/ref/teapot.exr
#include <gtest/gtest.h>

#include <iostream>

#include "reyes/compare/image_metrics.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/io/image_io.h"
#include "reyes/scene/rib_parser.h"

namespace reyes {
namespace {

TEST(TeapotRegression, MatchesTheStoredReference) {
  Scene scene = parse_rib_file(std::string(REYES_FIXTURES_DIR) + "/teapot.rib");
  RenderSettings settings;
  FrameOutput out = render_cpu(scene, settings);
  Image reference = read_exr(std::string(REYES_FIXTURES_DIR) + "/ref/teapot.exr");
  // Same code on the same kind of machine gives identical pixels; the thresholds leave room for
  // libm differences in pow/exp between machines (a few ULPs of a colour), nothing more.
  DiffThresholds t;
  t.fail = 1e-4;
  t.fail_relative = 1e-4;
  t.fail_percent = 0.01;
  t.warn = 1e-6;
  t.warn_percent = 0.1;
  t.hardfail = 0.01;
  t.include_z = true;
  DiffResult r = compare(out.image, reference, t);
  std::cout << format_summary(r, "render", "fixtures/ref/teapot.exr");
  EXPECT_EQ(r.verdict, DiffVerdict::kPass)
      << "regenerate with: build/bin/reyes render fixtures/teapot.rib -o fixtures/ref/teapot.exr";
  EXPECT_EQ(r.nan_test + r.inf_test, 0u);
}

}  // namespace
}  // namespace reyes
