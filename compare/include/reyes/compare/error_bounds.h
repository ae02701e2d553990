// The forward error model (reyes/core/float_error.h) applied to one dump: for every grid vertex,
// how far its P (each motion key), its normal's direction and its colour can lie from the exact
// values, from the scene's own primitives evaluated in double (the operands' magnitudes, the
// surface's derivatives and their conditioning) and the leaf the vertex was diced from. Then,
// for any covered sample, how far its depth and colour can lie from exact, and whether a
// corner's snap (and so the sample's coverage) can change. docs/verification.md section 7.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "reyes/frame/stage_data.h"
#include "reyes/scene/scene.h"

namespace reyes {

// Why a vertex's normal (and the colour shaded from it) has no useful bound; its position is
// still bounded and compared.
enum IllConditioned : uint8_t {
  kWellConditioned = 0,
  kCollapsedEdge = 1,      // a derivative vanishes (a pole): patch_normal's fallback may be taken
  kPoorConditioning = 2,   // the normal's angle bound exceeds the threshold
  kGrazing = 4,            // seen edge-on within the bounds: faceforward may turn the normal
  kDisplacedFallback = 8,  // a displaced grid's difference normal may fall back to the analytic one
};
std::string ill_conditioned_names(uint8_t flags);

struct VertexBound {
  float P[3];    // |P_c - exact P_c| per component, first motion key
  float raster;  // |raster x or y - exact| (pixels), the larger; first key
  float normal;  // angle between N and the exact normal (radians)
  float Ci[3];   // |Ci_c - exact| per channel
  uint8_t ill;   // IllConditioned bits
};

struct DumpBounds {
  double u = 0;             // the dump's unit roundoff
  double normal_threshold;  // radians: a larger angle bound is ill-conditioned
  std::vector<VertexBound> vertex;
  // |P_c - exact| at motion key slots 1 .. S-1, key-major like StageData::P_later.
  std::vector<float> P_later;
  // Per vertex: the raster position in the dump's own arithmetic, unsnapped (first key), for
  // the snap margins of static frames.
  std::vector<double> raster_x, raster_y;
  float later(size_t key_slot, size_t vertex, int c) const {
    return P_later[((key_slot - 1) * this->vertex.size() + vertex) * 3 + size_t(c)];
  }
};

// The default threshold of the normal's angle bound past which a vertex is ill-conditioned:
// 3e-2 rad (1.7 degrees), some 30 times the typical bound of a well-conditioned vertex; past it
// a plastic surface's colour bound (roughness 0.1) exceeds 0.05 and checks nothing an eye
// would miss. docs/verification.md section 7 gives the counts it leaves on each fixture.
inline constexpr double kIllConditionedAngle = 3e-2;

// Bounds for every vertex of `d`, a dump rendered from `scene` (its settings are the dump's:
// displacement on or off, the camera and the motion keys of info.json).
DumpBounds compute_bounds(const StageData& d, const Scene& scene,
                          double normal_threshold = kIllConditionedAngle);

// The bound of one covered sample's depth and colour (its winner's corners at its time and
// lens position), and whether its coverage could change: a corner of the winner within the
// errors of a snap boundary, and the sample within reach of an edge through it.
struct SampleBound {
  double depth = 0;
  double color[3] = {0, 0, 0};
  bool color_ill = false;          // a corner's colour is ill-conditioned
  bool coverage_unstable = false;  // a corner may snap elsewhere and the sample is near its edge
  bool snap_unstable = false;      // a corner may snap elsewhere
};

// Evaluates SampleBound for the samples of one dump. `other_u`: the unit roundoff of the
// implementation it is compared with (a corner can snap differently when the two raster
// positions straddle a boundary: its margin is taken against both implementations' errors).
class SampleBounder {
 public:
  SampleBounder(const StageData& d, const DumpBounds& b, double other_u);
  ~SampleBounder();
  SampleBound bound(size_t sample_index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reyes
