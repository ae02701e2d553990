// Where each rasterizer is sound, as `reyes sweep` measured it (docs/tradeoffs.md): the
// nearest-neighbour fill (a micropolygon fills the pixel its centre is in) leaves see-through
// holes once micropolygons grow past about a pixel. `reyes render` warns outside that range.
#pragma once

#include <string>

#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

// The largest shading rate at which the nearest fill left no hole on the measured fixtures
// (teapot and eye_split, 256x256: holes from 1, none at 0.5 and below).
constexpr float kNearestSoundShadingRate = 0.5f;

// Why these settings are outside the rasterizer's sound range, or "" when they are inside.
std::string rasterizer_soundness_warning(const Scene& scene, const RenderSettings& settings);

}  // namespace reyes
