#include "reyes/compare/rasterizer_soundness.h"

#include <cstdio>

namespace reyes {

std::string rasterizer_soundness_warning(const Scene& scene, const RenderSettings& settings) {
  if (settings.rasterizer != Rasterizer::kNearest) return "";
  const float rate = scene.options.shading_rate;
  if (rate <= kNearestSoundShadingRate) return "";
  char b[400];
  std::snprintf(b, sizeof b,
                "--raster nearest at shading rate %g: the nearest-neighbour fill leaves "
                "see-through holes when micropolygons are larger than about a pixel (measured "
                "from shading rate 1; none at %g and below, docs/tradeoffs.md); use "
                "--shading-rate %g or less, or --raster bbox",
                double(rate), double(kNearestSoundShadingRate), double(kNearestSoundShadingRate));
  return b;
}

}  // namespace reyes
