// `reyes verify`: renders a scene with dumps on each backend and runs every check on it (the
// oracle, dump-diff between backends, image metrics against fixtures/ref/<stem>.exr, the
// float-vs-double drift of the reference), then writes report.json and report.html.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "reyes/compare/report.h"
#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

struct VerifyOptions {
  std::string scene_path;
  // One render per backend, each with the settings that apply to it (settings.backend names it).
  std::vector<RenderSettings> renders = {RenderSettings{}};
  std::string report_dir = "out/verify";
  std::string ref_dir;   // default: <scene dir>/ref
  bool drift = true;     // float-vs-double drift of the reference
  bool physical = true;  // the physical (tessellated-surface) check, informational
  int tessellation = 32;
  std::string overrides;  // the render options as typed, for the reproduce commands
  bool quiet = false;
};

// Renders `scene` with `settings` on settings.backend (the CLI passes render_frame); throws
// with a clear message when the backend is not available. The verification library depends on
// no renderer: it is handed one.
using VerifyRenderer = std::function<FrameOutput(const Scene&, const RenderSettings&)>;

// Runs the checks; returns the report (exit status = int(report.verdict())).
Report run_verify(const Scene& scene, const VerifyOptions& options, const VerifyRenderer& render);

// Drift bound (docs/verification.md): mean absolute error of the float image against the
// double image.
constexpr double kDriftWarnMeanAbs = 2e-3, kDriftFailMeanAbs = 5e-3;

}  // namespace reyes
