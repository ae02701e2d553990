// What every renderer derives the same way from a scene and its settings: sampler and split
// parameters, the raster target, the pixel filter's weight table, the FrameInfo of its dumps,
// the image channels and metadata, and the process's peak memory.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "reyes/core/motion.h"
#include "reyes/core/rasterize.h"
#include "reyes/core/sampler.h"
#include "reyes/core/split_decision.h"
#include "reyes/frame/image.h"
#include "reyes/frame/render_settings.h"
#include "reyes/frame/stage_data.h"
#include "reyes/scene/scene.h"

namespace reyes {

// A scene the renderer cannot render as given (e.g. more motion keys than it supports): bad
// input, found when the frame is set up.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The frame's motion and lens. Key times are the union of the primitives' motion keys inside
// the shutter plus its ends, normalized to [0, 1] (at most kMaxMotionKeys, else SceneError);
// one key when the shutter has zero length or nothing moves. Sampling is 3D (each sample at its
// own time and lens position) when anything moves or a lens is set; otherwise the frame takes
// the static path and pays nothing for motion or depth of field.
struct FrameMotion {
  MotionKeys keys;
  std::vector<double> key_times;  // absolute (RIB) times of the keys
  bool lens = false;
  int slots() const { return motion_key_slots(keys.count); }
  bool sampled_3d() const { return keys.count > 1 || lens; }
};
FrameMotion frame_motion(const Scene& scene);

// The height of the CPU's bucket rows (reference/cpu/src/bucket_rows.cpp): Option "limits"
// "bucketsize"'s when the scene sets it; else 16 pixels, or 128 for a 3D-sampled frame, whose
// micropolygons each reach many rows over the shutter and the lens and are placed at every
// sample time and lens position again in each (docs/reliability.md, section 1b, measures it).
// At most the frame's height.
int bucket_row_height(const RenderOptions& options, const FrameMotion& motion);

// Primitive `prim`'s camera-space control points at each of the frame's key slots
// (frame.slots() of them; keys past keys.count repeat the last). A static frame gets the
// primitive at shutter open.
std::vector<BezierPatch<double>> primitive_keys(const Scene& scene, const FrameMotion& frame,
                                                size_t prim);

// Settings that cannot render this scene: throws std::invalid_argument saying what to change
// (the nearest-neighbour fill has no time or lens).
void check_frame_settings(const Scene& scene, const RenderSettings& settings);

// Sampler parameters for a scene (PixelSamples, Hider jitter) and the settings' seed/strategy.
SamplerParams sampler_for(const Scene& scene, const RenderSettings& settings);

template <typename T>
SplitParams<T> split_params_for(const RenderOptions& options);

// Resolution, sampler, depth range and rasterizer of the Sample stage (no position table).
RasterTarget raster_target_for(const Scene& scene, const RenderSettings& settings);

// The pixel filter tabulated at every whole fixed-point offset from a pixel centre: a sample's
// offset is always k/256 px, so this table is exact. weights[(iy + ty) * (2 tx + 1) + ix + tx]
// = pixel_filter_weight(ix / 256, iy / 256) for |ix| <= tx, |iy| <= ty; rx, ry: the filter's
// reach in whole pixels around the pixel being filtered.
struct FilterTable {
  int tx = 0, ty = 0, rx = 0, ry = 0;
  std::vector<float> weights;
};
FilterTable filter_table_for(const PixelFilter& filter);

FrameInfo frame_info_for(const Scene& scene, const RenderSettings& settings);

// R G B A Z, then with moments R.sum R.sumsq G.sum G.sumsq B.sum B.sumsq count.
std::vector<std::string> image_channel_names(bool moments);

// The settings that made the image, as EXR header attributes ("reyes:backend", ...).
void write_settings_metadata(const RenderSettings& settings, Image& image);

uint64_t peak_rss_bytes();

}  // namespace reyes
