// How to render a frame: the backend and every switch it reads (precision, rasterizer, sampler
// strategy, the GPU's kernel choices, what to keep), beside the scene. Plain data: every
// switch is a field here, set from the command line, written into the EXR metadata and
// --stats, and refused by a backend that does not honour it (reyes/backend/render.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "reyes/core/rasterize.h"
#include "reyes/core/sampler.h"

namespace reyes {

enum class Backend { kCpu, kGpu };
enum class Precision { kFloat, kDouble };

enum class GpuSchedule {
  kMegakernel,  // one persistent kernel, procedures feeding each other through queues
  kMultipass,   // baseline: one launch per split level, then dice/shade, then sample
};
enum class GpuResolve {
  kTable,   // per covered sample: its winner found through a micropolygon-id hash table
  kRaster,  // a warp per grid re-rasterizes every micropolygon (the earlier design)
};
enum class GpuFilter {
  kTiled,   // a block per 32x8 tile, samples staged in shared memory
  kDirect,  // a thread per pixel reading the sample buffer
};

// The GPU's kernel choices. The defaults are the measured fastest (docs/gpu.md); the others
// are kept to compare against and must give the same image.
struct GpuSettings {
  GpuSchedule schedule = GpuSchedule::kMegakernel;
  int device = 0;
  int megakernel_min_blocks = 1;  // __launch_bounds__ min blocks per SM: 1, 2 or 4
  bool sample_table = true;       // rasterizer reads sample positions from a table (vs re-hash)
  GpuResolve resolve = GpuResolve::kTable;
  GpuFilter filter = GpuFilter::kTiled;
  // Testing: start every queue and pool at this many items (0: the remembered capacities).
  // Small values force the overflow path (rerun with larger capacities).
  uint32_t initial_capacity = 0;
  // Device memory reyes's arrays may hold (--gpu-max-memory; 0: what the device has). Over it a
  // frame is refused with ResourceLimitExceeded, as when the device itself runs out.
  uint64_t max_device_memory = 0;
  // Sample the frame in bands of at most this many rows (--gpu-band-rows; 0: the whole frame at
  // once when its sample buffer fits the device memory it may use, else the tallest bands that
  // fit). Each band runs the frame's geometry again; the image is the whole frame's bit for bit.
  int band_rows = 0;
  // Testing (--gpu-inject-fault trap): a kernel that traps before the frame's own launches, so
  // the launch-failure path can be shown to lose the frame cleanly.
  bool inject_trap = false;
  bool operator==(const GpuSettings& o) const {
    return schedule == o.schedule && device == o.device &&
           megakernel_min_blocks == o.megakernel_min_blocks && sample_table == o.sample_table &&
           resolve == o.resolve && filter == o.filter && initial_capacity == o.initial_capacity &&
           max_device_memory == o.max_device_memory && band_rows == o.band_rows &&
           inject_trap == o.inject_trap;
  }
  bool operator!=(const GpuSettings& o) const { return !(*this == o); }
};

struct RenderSettings {
  Backend backend = Backend::kCpu;
  Precision precision = Precision::kFloat;
  int threads = 0;  // CPU worker threads; 0: all hardware threads
  Rasterizer rasterizer = Rasterizer::kBoundingBox;
  uint32_t seed = 0;
  TimeLensStrategy time_lens = TimeLensStrategy::kRandom;
  int repeat_tile = 4;   // repetitive strategy: pixels this far apart share times and lenses
  bool moments = false;  // add R.sum R.sumsq ... count channels (reyes diff --welch)
  bool keep_stage_data = false;  // fill FrameOutput::stages (for --dump and the checks)
  GpuSettings gpu;               // read by the GPU backend only
  // Resource limits (reyes/frame/resource_limits.h): host memory the frame may need (0: the
  // machine's available memory) and Bound/Split work items (0: kDefaultMaxWorkItems).
  uint64_t max_memory_bytes = 0;
  uint64_t max_work_items = 0;
  // Called with (stage name, fraction of that stage done), at most a few times a second and
  // never from two threads at once (reyes/frame/progress.h); may be empty.
  std::function<void(const char*, double)> progress;
};

const char* backend_name(Backend b);  // "cpu" | "gpu"
const char* precision_name(Precision p);
const char* rasterizer_name(Rasterizer r);  // "bbox" | "nearest"
const char* time_lens_name(TimeLensStrategy s);
const char* gpu_schedule_name(GpuSchedule s);
const char* gpu_resolve_name(GpuResolve r);
const char* gpu_filter_name(GpuFilter f);

// "key=value" pairs of every GPU switch, e.g. "schedule=megakernel min_blocks=1 ...": what the
// EXR metadata and --stats record.
std::string gpu_settings_text(const GpuSettings& g);

}  // namespace reyes
