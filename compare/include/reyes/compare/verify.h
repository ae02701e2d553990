// `reyes verify`: renders a scene with dumps on each backend and runs every check on it (the
// oracle, the scene's own expectations, dump-diff between backends, image metrics against the
// reference made at the same settings, the float-vs-double drift of the reference), then
// writes report.json and report.html.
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
  std::string ref_dir;  // default: <scene dir>/ref
  // References are named by the settings they were made at: <stem>.exr without overrides,
  // <stem>@<tag>.exr (tag e.g. "256x256_spp4") with them, each beside a <same name>.json of
  // thresholds and settings. So a render at other settings never meets, or overwrites, them.
  std::string reference_tag;
  bool write_reference = false;    // (cpu) write the reference for these settings, then compare
  std::string regenerate_command;  // how to remake it, for the report and the JSON
  std::string expect_path;         // default: <scene dir>/<stem>.expect.json
  bool drift = true;               // float-vs-double drift of the reference
  bool physical = true;            // the physical (tessellated-surface) check, informational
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

// The reference image for `scene_path` and `tag`: <ref_dir>/<stem>.exr or <stem>@<tag>.exr.
std::string reference_image_path(const std::string& ref_dir, const std::string& scene_path,
                                 const std::string& tag);

// Drift bound (docs/verification.md): mean absolute error of the float image against the
// double image.
constexpr double kDriftWarnMeanAbs = 2e-3, kDriftFailMeanAbs = 5e-3;

}  // namespace reyes
