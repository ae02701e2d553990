#include "reyes/frame/frame_setup.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>

#include "reyes/core/pixel_filter.h"
#include "reyes/scene/scene_motion.h"

namespace reyes {

const char* backend_name(Backend b) {
  return b == Backend::kGpu ? "gpu" : "cpu";
}
const char* precision_name(Precision p) {
  return p == Precision::kDouble ? "double" : "float";
}
const char* rasterizer_name(Rasterizer r) {
  return r == Rasterizer::kNearest ? "nearest" : "bbox";
}
const char* time_lens_name(TimeLensStrategy s) {
  switch (s) {
    case TimeLensStrategy::kCoherent:
      return "coherent";
    case TimeLensStrategy::kRepetitive:
      return "repetitive";
    default:
      return "random";
  }
}
const char* gpu_schedule_name(GpuSchedule s) {
  return s == GpuSchedule::kMultipass ? "multipass" : "megakernel";
}
const char* gpu_resolve_name(GpuResolve r) {
  return r == GpuResolve::kRaster ? "raster" : "table";
}
const char* gpu_filter_name(GpuFilter f) {
  return f == GpuFilter::kDirect ? "direct" : "tiled";
}

std::string gpu_settings_text(const GpuSettings& g) {
  return std::string("schedule=") + gpu_schedule_name(g.schedule) +
         " device=" + std::to_string(g.device) +
         " min_blocks=" + std::to_string(g.megakernel_min_blocks) +
         " sample_table=" + (g.sample_table ? "on" : "off") +
         " resolve=" + gpu_resolve_name(g.resolve) + " filter=" + gpu_filter_name(g.filter) +
         (g.initial_capacity ? " initial_capacity=" + std::to_string(g.initial_capacity) : "") +
         (g.max_device_memory ? " max_memory=" + std::to_string(g.max_device_memory) : "") +
         (g.band_rows ? " band_rows=" + std::to_string(g.band_rows) : "") +
         (g.inject_trap ? " inject_fault=trap" : "");
}

int bucket_row_height(const RenderOptions& o, const FrameMotion& motion) {
  const int rows = o.bucket_size[1] > 0 ? o.bucket_size[1] : motion.sampled_3d() ? 128 : 16;
  return std::max(1, std::min(rows, o.camera.yres));
}

FrameMotion frame_motion(const Scene& scene) {
  FrameMotion f;
  const RenderOptions& o = scene.options;
  f.lens = o.camera.has_lens();
  const double open = o.shutter_open, close = o.shutter_close;
  f.key_times = {open};
  if (close > open) {
    bool moves = false;
    std::vector<double> inside = {open, close};
    for (const Primitive& p : scene.primitives) {
      if (p.motion_times.empty()) continue;
      moves = true;
      for (double t : p.motion_times)
        if (t > open && t < close) inside.push_back(t);
    }
    if (moves) f.key_times = union_of_times(inside, {});
  }
  if (f.key_times.size() > size_t(kMaxMotionKeys))
    throw SceneError("the scene's motion has " + std::to_string(f.key_times.size()) +
                     " distinct key times inside the shutter; at most " +
                     std::to_string(kMaxMotionKeys) + " are supported");
  f.keys.count = int(f.key_times.size());
  for (int k = 0; k < kMaxMotionKeys; ++k) {
    const double t = f.key_times[size_t(k < f.keys.count ? k : f.keys.count - 1)];
    f.keys.time[k] = f.keys.count > 1 ? float((t - open) / (close - open)) : 0.0f;
  }
  return f;
}

std::vector<BezierPatch<double>> primitive_keys(const Scene& scene, const FrameMotion& frame,
                                                size_t prim) {
  const Primitive& p = scene.primitives[prim];
  std::vector<BezierPatch<double>> keys(size_t(frame.slots()));
  for (size_t k = 0; k < keys.size(); ++k) {
    const double t = frame.key_times[std::min(k, frame.key_times.size() - 1)];
    keys[k] = p.motion_times.empty() ? p.patch : patch_at(p.motion_times, p.motion_patches, t);
  }
  return keys;
}

void check_frame_settings(const Scene& scene, const RenderSettings& settings) {
  if (settings.rasterizer == Rasterizer::kNearest && frame_motion(scene).sampled_3d())
    throw std::invalid_argument(
        "--raster nearest: the nearest-neighbour fill has no time or lens position; a scene with "
        "motion blur or depth of field needs --raster bbox");
}

SamplerParams sampler_for(const Scene& scene, const RenderSettings& settings) {
  SamplerParams p;
  p.strata_x = scene.options.pixel_samples_x;
  p.strata_y = scene.options.pixel_samples_y;
  p.jitter = scene.options.jitter;
  p.seed = settings.seed;
  p.time_lens = settings.time_lens;
  p.repeat_tile = settings.repeat_tile;
  return p;
}

template <typename T>
SplitParams<T> split_params_for(const RenderOptions& options) {
  SplitParams<T> p;
  p.camera = options.camera.as<T>();
  p.micropolygon_side = T(std::sqrt(double(options.shading_rate)));
  p.grid_size = options.grid_size;
  p.eye_split_limit = options.eye_splits;
  p.crack_free = options.crack_free_dicing;
  float radius = std::max(options.filter.xwidth, options.filter.ywidth) * 0.5f;
  p.cull_padding = T(radius + 1.0f);
  return p;
}

template SplitParams<float> split_params_for<float>(const RenderOptions&);
template SplitParams<double> split_params_for<double>(const RenderOptions&);

RasterTarget raster_target_for(const Scene& scene, const RenderSettings& settings) {
  const Camera& cam = scene.options.camera;
  RasterTarget t;
  t.width = cam.xres;
  t.height = cam.yres;
  t.sampler = sampler_for(scene, settings);
  t.near_clip = float(cam.near_clip);
  t.far_clip = float(std::fmin(cam.far_clip, 3.0e38));
  t.rasterizer = settings.rasterizer;
  return t;
}

FilterTable filter_table_for(const PixelFilter& f) {
  FilterTable t;
  t.tx = int(std::floor(f.xwidth * 0.5f * kSubpixel));
  t.ty = int(std::floor(f.ywidth * 0.5f * kSubpixel));
  t.rx = (t.tx + kSubpixel / 2) / kSubpixel;
  t.ry = (t.ty + kSubpixel / 2) / kSubpixel;
  const int w = 2 * t.tx + 1;
  t.weights.resize(size_t(w) * size_t(2 * t.ty + 1));
  for (int iy = -t.ty; iy <= t.ty; ++iy)
    for (int ix = -t.tx; ix <= t.tx; ++ix)
      t.weights[size_t(iy + t.ty) * size_t(w) + size_t(ix + t.tx)] =
          pixel_filter_weight(f, float(ix) / float(kSubpixel), float(iy) / float(kSubpixel));
  return t;
}

FrameInfo frame_info_for(const Scene& scene, const RenderSettings& settings) {
  FrameInfo info;
  info.backend = backend_name(settings.backend);
  info.precision = precision_name(settings.precision);
  info.scene = scene.source_path;
  info.width = scene.options.camera.xres;
  info.height = scene.options.camera.yres;
  info.sampler = sampler_for(scene, settings);
  info.rasterizer = settings.rasterizer;
  info.camera = scene.options.camera;
  info.motion = frame_motion(scene).keys;
  info.shutter_open = scene.options.shutter_open;
  info.shutter_close = scene.options.shutter_close;
  info.shading_rate = scene.options.shading_rate;
  info.grid_size = scene.options.grid_size;
  info.eye_split_limit = scene.options.eye_splits;
  info.crack_free_dicing = scene.options.crack_free_dicing;
  info.displacement = scene.options.displacement;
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

void write_settings_metadata(const RenderSettings& settings, Image& image) {
  image.metadata["reyes:backend"] = backend_name(settings.backend);
  image.metadata["reyes:precision"] = precision_name(settings.precision);
  image.metadata["reyes:sampler"] =
      std::string(time_lens_name(settings.time_lens)) +
      (settings.time_lens == TimeLensStrategy::kRepetitive
           ? " " + std::to_string(settings.repeat_tile) + "x" + std::to_string(settings.repeat_tile)
           : std::string());
  if (settings.backend == Backend::kGpu) {
    image.metadata["reyes:gpu_schedule"] = gpu_schedule_name(settings.gpu.schedule);
    image.metadata["reyes:gpu_settings"] = gpu_settings_text(settings.gpu);
  }
}

uint64_t peak_rss_bytes() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return uint64_t(ru.ru_maxrss) * 1024;
}

}  // namespace reyes
