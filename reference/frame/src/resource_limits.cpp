#include "reyes/frame/resource_limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "reyes/frame/frame_setup.h"

namespace reyes {

namespace {

// Vertices per micropolygon of a grid, (nu+1)(nv+1)/(nu nv): 1.13 for 16x16 grids, more for
// smaller ones; 1.25 covers grids down to about 8x8.
constexpr double kVerticesPerMicropolygon = 1.25;

double host_bytes_per_sample(const RenderSettings& s, const FrameMotion& motion) {
  if (s.backend == Backend::kGpu) return s.keep_stage_data ? 60.0 : 0.0;
  const double always =
      8 /* position */ + 8 /* key */ + 12 /* colour */ + 0.5 /* pass 2's winner ids */;
  // A 3D-sampled frame under the random strategy adds each sample's time and lens position and
  // its time stratum (the other strategies' pattern is a few cells).
  const bool per_sample_pattern = motion.sampled_3d() && s.time_lens == TimeLensStrategy::kRandom;
  const double moving = per_sample_pattern ? 12 + 2 : 0;
  return always + moving + (s.keep_stage_data ? 8 /* winners */ + 32 /* dump record */ : 0);
}

double host_bytes_per_vertex(const RenderSettings& s, const FrameMotion& motion) {
  const double scalar = s.precision == Precision::kDouble ? 8 : 4;
  const double later_keys = motion.keys.count > 1 ? double(motion.slots() - 1) : 0;
  const double stage_data = 80 /* P N as double, u v, Ci Oi */ + (6 * scalar + 8) /* grid
      payload */ + 24 /* shaded payload */ + later_keys * (24 + 3 * scalar) /* P per key */;
  if (s.backend == Backend::kGpu) return s.keep_stage_data ? 44 + stage_data : 0;
  // P N Ci u v, and the copy the backface cull compacts into; P at the later motion keys.
  const double grid = 9 * scalar + 8 + (6 * scalar + 8) + later_keys * 3 * scalar;
  return grid + (s.keep_stage_data ? stage_data : 0);
}

// Micropolygons the primitive is expected to dice into: its control hull's raster bound,
// clipped to the padded screen, over the shading rate (0 when it is culled).
double estimated_micropolygons(const Primitive& prim, const RenderOptions& options) {
  const Camera& cam = options.camera;
  const double pad = std::max(options.filter.xwidth, options.filter.ywidth) * 0.5 + 1.0;
  const double screen_area = (cam.xres + 2 * pad) * (cam.yres + 2 * pad);
  double zmin = prim.patch.p[0].z, zmax = zmin;
  for (const Vec3<double>& p : prim.patch.p) zmin = std::min(zmin, p.z), zmax = std::max(zmax, p.z);
  if (!(zmax >= cam.near_clip) || !(zmin <= cam.far_clip)) return 0;
  double area = screen_area;
  if (!(cam.projection == Projection::kPerspective && zmin < cam.near_clip)) {
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (const Vec3<double>& p : prim.patch.p) {
      const Vec3<double> r = project_to_raster(cam, p);
      x0 = std::min(x0, r.x), x1 = std::max(x1, r.x);
      y0 = std::min(y0, r.y), y1 = std::max(y1, r.y);
    }
    x0 = std::max(x0, -pad), y0 = std::max(y0, -pad);
    x1 = std::min(x1, cam.xres + pad), y1 = std::min(y1, cam.yres + pad);
    if (x1 < x0 || y1 < y0) return 0;
    // At least one micropolygon: a patch smaller than a pixel still makes a grid.
    area = std::min(screen_area, (x1 - x0) * (y1 - y0));
  }
  // Crack-free dicing rounds each edge's rate up to a power of two and the grid's rate up to
  // its edges': about twice the micropolygons (measured 2.1x to 2.4x on the fixtures,
  // docs/crack-free-dicing.md).
  const double crack_free = options.crack_free_dicing ? 2.0 : 1.0;
  return std::max(1.0, crack_free * area / double(options.shading_rate));
}

std::string format_count(double n) {
  char buf[32];
  if (n < 1e6)
    std::snprintf(buf, sizeof buf, "%.0f", n);
  else
    std::snprintf(buf, sizeof buf, "%.3g", n);
  return buf;
}

// Bytes per sample keep their half byte (the winner-id bits): "28.5", "60".
std::string format_per_sample(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", bytes);
  return buf;
}

}  // namespace

std::string format_bytes(double bytes) {
  static const char* const kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int unit = 0;
  while (bytes >= 1024 && unit < 6) bytes /= 1024, ++unit;
  char buf[32];
  std::snprintf(buf, sizeof buf, unit == 0 ? "%.0f %s" : "%.3g %s", bytes, kUnits[unit]);
  return buf;
}

bool parse_byte_size(const std::string& text, uint64_t& bytes) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !(value >= 0) || !std::isfinite(value)) return false;
  std::string suffix(end);
  for (char& c : suffix) c = char(std::toupper(static_cast<unsigned char>(c)));
  if (suffix.size() > 1 && suffix.back() == 'B') suffix.pop_back();
  if (suffix.size() > 1 && suffix.back() == 'I') suffix.pop_back();
  static const std::string kSuffixes = "KMGTP";
  double scale = 1;
  if (!suffix.empty()) {
    const size_t k = kSuffixes.find(suffix);
    if (suffix.size() != 1 || k == std::string::npos) return false;
    scale = std::pow(1024.0, double(k + 1));
  }
  const double total = value * scale;
  if (total >= 18446744073709551615.0) return false;
  bytes = uint64_t(total);
  return true;
}

std::string FrameMemoryEstimate::describe() const {
  return "sample buffers " +
         (bucket_rows ? "(" + std::to_string(bucket_rows) + " rows at once) " : std::string()) +
         format_count(samples) + " samples x " + format_per_sample(bytes_per_sample) +
         " B = " + format_bytes(sample_buffers) + ", image " + format_bytes(image) +
         ", geometry ~" + format_count(micropolygons) +
         " micropolygons = " + format_bytes(geometry);
}

FrameMemoryEstimate estimate_frame_memory(const Scene& scene, const RenderSettings& settings) {
  const RenderOptions& o = scene.options;
  FrameMemoryEstimate e;
  const double pixels = double(o.camera.xres) * double(o.camera.yres);
  e.samples = pixels * double(o.pixel_samples_x) * double(o.pixel_samples_y);
  const FrameMotion motion = frame_motion(scene);
  if (settings.backend == Backend::kCpu && !settings.keep_stage_data) {
    // Bucket rows (reference/cpu/src/bucket_rows.cpp): the rows the filter reaches above the
    // row being filtered, that row and the one being sampled.
    const int row = bucket_row_height(o, motion);
    const int reach = filter_table_for(o.filter).ry;
    const int rows = std::min(o.camera.yres, row * (2 + (reach + row - 1) / row));
    e.bucket_rows = rows;
    e.samples = double(o.camera.xres) * rows * double(o.pixel_samples_x) * o.pixel_samples_y;
  }
  e.bytes_per_sample = host_bytes_per_sample(settings, motion);
  e.sample_buffers = e.samples * e.bytes_per_sample;
  // Float channels, plus an 8-bit RGBA preview.
  e.image = pixels * (double(image_channel_names(settings.moments).size()) * 4 + 4);
  for (const Primitive& prim : scene.primitives)
    e.micropolygons += estimated_micropolygons(prim, o);
  e.geometry = e.micropolygons * kVerticesPerMicropolygon * host_bytes_per_vertex(settings, motion);
  return e;
}

uint64_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string key, unit;
    uint64_t value = 0;
    if (fields >> key >> value >> unit && key == "MemAvailable:")
      return unit == "kB" ? value * 1024 : value;
  }
  return 0;
}

uint64_t memory_limit_for(const RenderSettings& settings) {
  return settings.max_memory_bytes ? settings.max_memory_bytes : available_memory_bytes();
}

uint64_t work_item_limit_for(const RenderSettings& settings) {
  return settings.max_work_items ? settings.max_work_items : kDefaultMaxWorkItems;
}

void check_frame_resources(const Scene& scene, const RenderSettings& settings) {
  const RenderOptions& o = scene.options;
  const std::string frame = std::to_string(o.camera.xres) + "x" + std::to_string(o.camera.yres) +
                            " at " + format_count(double(o.pixel_samples_x) * o.pixel_samples_y) +
                            " spp";
  const FrameMemoryEstimate e = estimate_frame_memory(scene, settings);
  const uint64_t limit = memory_limit_for(settings);
  const std::string estimate =
      "needs an estimated " + format_bytes(e.total()) + " (" + e.describe() + ")";
  if (limit != 0 && e.total() > double(limit)) {
    const std::string source = settings.max_memory_bytes
                                   ? std::string("--max-memory")
                                   : std::string("the available memory (MemAvailable)");
    throw ResourceLimitExceeded(
        "the frame (" + frame + ") " + estimate + ", over the limit of " +
        format_bytes(double(limit)) + " (" + source +
        "); lower --resolution (Format) or --spp (PixelSamples), raise --shading-rate, or "
        "raise --max-memory if the machine has the memory");
  }
  if (e.samples > double(kMaxSamplesPerFrame))
    throw ResourceLimitExceeded("the frame (" + frame + ") has " + format_count(e.samples) +
                                " samples, over the whole-frame sampler's limit of " +
                                format_count(double(kMaxSamplesPerFrame)) +
                                " (32-bit sample indices; it " + estimate +
                                "); lower --resolution (Format) or --spp (PixelSamples)");
}

}  // namespace reyes
