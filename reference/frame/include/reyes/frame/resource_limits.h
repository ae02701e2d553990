// What a frame may use before it starts: its memory, estimated from the scene and settings
// before anything per-pixel is allocated, against a limit (--max-memory, default the machine's
// available memory); the largest sample buffer the 32-bit sample index allows; and the cap on
// Bound/Split work items that stops a pathological split tree. Over any of them the frame is
// refused with ResourceLimitExceeded (exit 71) saying what to change.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

struct ResourceLimitExceeded : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The rasterizer and the dump records index samples with 32-bit signed arithmetic
// ((py * width + px) * spp), so a whole-frame sample buffer holds at most this many samples.
constexpr uint64_t kMaxSamplesPerFrame = 2147483647ull;

// Default cap on Bound/Split work items (bound tests) per frame: far above any real scene
// (the 1080p teapot needs about 10 thousand) and below what the leaf records alone would make
// of the memory of this kind of machine.
constexpr uint64_t kDefaultMaxWorkItems = uint64_t(1) << 25;

// Host memory of one frame, in bytes (doubles: a pathological Format must not overflow).
// The sample-buffer and image terms are exact for the CPU's samplers; the geometry term is an
// estimate (see estimate_frame_memory).
struct FrameMemoryEstimate {
  double samples = 0;   // samples held at once: width * height * spp, or a few bucket rows' worth
  int bucket_rows = 0;  // rows of pixels the sample buffers hold (0: the whole frame)
  double bytes_per_sample = 0;  // what the backend keeps per sample on the host
  double sample_buffers = 0;    // samples * bytes_per_sample
  double image = 0;             // the output image (and its EXR/PNG encodings)
  double micropolygons = 0;     // estimated from the primitives' screen coverage
  double geometry = 0;          // grids, shading and (when kept) stage-data copies
  double total() const { return sample_buffers + image + geometry; }
  // "sample buffers 4e12 samples x 28.5 B = 103 TiB, image ..., geometry ...".
  std::string describe() const;
};

// The one place the frame's memory is estimated (render_frame checks it before dispatching).
// The CPU samples a static frame without stage data bucket row by bucket row: it holds the
// rows a pixel's filter support reaches plus the row being sampled. Per sample the CPU
// keeps its position (8 B), visibility key (8 B) and colour (12 B), plus winners (8 B) and the
// dump record (32 B) with stage data; the GPU backend keeps only the image on the host, plus
// 60 B per sample when it copies stage data back. Geometry: every primitive in front of the
// camera adds the screen area of its control hull's raster bound (clipped to the padded
// screen; the whole screen when it crosses the eye plane) divided by the shading rate, as
// micropolygons, each costing its vertex arrays.
FrameMemoryEstimate estimate_frame_memory(const Scene& scene, const RenderSettings& settings);

// MemAvailable from /proc/meminfo, in bytes; 0 when unknown.
uint64_t available_memory_bytes();

// The limit a frame is held to: settings.max_memory_bytes, or the available memory.
uint64_t memory_limit_for(const RenderSettings& settings);
uint64_t work_item_limit_for(const RenderSettings& settings);

// Throws ResourceLimitExceeded when the frame's samples exceed kMaxSamplesPerFrame or its
// estimated memory exceeds memory_limit_for(settings); the message gives the estimate, the
// limit and what to change.
void check_frame_resources(const Scene& scene, const RenderSettings& settings);

// "1.5 GiB", "102 TiB".
std::string format_bytes(double bytes);

// Parses "8G", "512M", "1.5T", "1073741824" (binary units, optional "iB"/"B"); false if not.
bool parse_byte_size(const std::string& text, uint64_t& bytes);

}  // namespace reyes
