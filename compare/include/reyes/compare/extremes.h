// `reyes sweep --extremes`: float against double on families of scenes generated in code, each
// pushed along one parameter to a numerical extreme (docs/architecture.md, numerical extremes): the
// same patch far from the origin with the camera following, tiny and huge patches, extreme shading
// rates, grazing angles, a surface passing ever closer to the eye through the near plane. Per
// point: the float-vs-double image error, leaf/grid differences and sample coverage differences
// (the dump diff of the two renders), and whether either render failed and how. The breakdown point
// of a family is its first value where the float output is no longer acceptable.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

struct ExtremeFamily {
  std::string name;       // "translation"
  std::string parameter;  // "distance from the origin (scene units)"
  std::string description;
  std::vector<double> values;  // from benign to extreme
  // RIB text of the scene at one value (parsed with the real RIB reader, so transforms are
  // composed as a user's scene would be).
  std::function<std::string(double)> scene_rib;
};

// The families and their values (docs/tradeoffs.md lists them).
const std::vector<ExtremeFamily>& extreme_families();

// Float output is acceptable when it rendered, has no NaN/Inf, and its mean absolute error
// against the double render over R G B is at most this (verify's drift warning bound).
constexpr double kExtremeAcceptableMeanAbs = 2e-3;

// Renders `scene` with `settings`; throws on failure (the CLI passes render_frame).
using ExtremeRenderer = std::function<FrameOutput(const Scene&, const RenderSettings&)>;
using ExtremeProgress = std::function<void(const std::string&)>;

// Renders every family at every value in float and double on the CPU (`threads` workers),
// and writes DIR/extremes.json and DIR/extremes.html (one plot per family: error against the
// parameter, log axes, the breakdown point marked). Returns extremes.json's content.
nlohmann::json run_extremes(const std::string& dir, int threads, const ExtremeRenderer& render,
                            const ExtremeProgress& progress, const std::string& command);

// One family at one value: {"value", "float": {...}, "double": {...}, "error": {...},
// "acceptable", "verdict", "message"}.
nlohmann::json measure_extreme(const ExtremeFamily& family, double value, int threads,
                               const ExtremeRenderer& render);

// extremes.html from extremes.json (static SVG, no script).
std::string extremes_report_html(const nlohmann::json& report);

}  // namespace reyes
