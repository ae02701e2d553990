#include "reyes/frame/frame_setup.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>

namespace reyes {

SamplerParams sampler_for(const Scene& scene, const RenderSettings& settings) {
  SamplerParams p;
  p.strata_x = scene.options.pixel_samples_x;
  p.strata_y = scene.options.pixel_samples_y;
  p.jitter = scene.options.jitter;
  p.seed = settings.seed;
  p.time_lens = settings.time_lens;
  return p;
}

template <typename T>
SplitParams<T> split_params_for(const RenderOptions& options) {
  SplitParams<T> p;
  p.camera = options.camera.as<T>();
  p.micropolygon_side = T(std::sqrt(double(options.shading_rate)));
  p.grid_size = options.grid_size;
  p.eye_split_limit = options.eye_splits;
  float radius = std::max(options.filter.xwidth, options.filter.ywidth) * 0.5f;
  p.cull_padding = T(radius + 1.0f);
  return p;
}

template SplitParams<float> split_params_for<float>(const RenderOptions&);
template SplitParams<double> split_params_for<double>(const RenderOptions&);

FrameInfo frame_info_for(const Scene& scene, const RenderSettings& settings,
                         const std::string& backend, const std::string& precision) {
  FrameInfo info;
  info.backend = backend;
  info.precision = precision;
  info.scene = scene.source_path;
  info.width = scene.options.camera.xres;
  info.height = scene.options.camera.yres;
  info.sampler = sampler_for(scene, settings);
  info.rasterizer = settings.rasterizer;
  info.camera = scene.options.camera;
  info.shading_rate = scene.options.shading_rate;
  info.grid_size = scene.options.grid_size;
  info.eye_split_limit = scene.options.eye_splits;
  return info;
}

std::vector<std::string> image_channel_names(bool moments) {
  std::vector<std::string> names = {"R", "G", "B", "A", "Z"};
  if (moments) {
    for (const char* c : {"R", "G", "B"}) {
      names.push_back(std::string(c) + ".sum");
      names.push_back(std::string(c) + ".sumsq");
    }
    names.push_back("count");
  }
  return names;
}

uint64_t peak_rss_bytes() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return uint64_t(ru.ru_maxrss) * 1024;
}

}  // namespace reyes
