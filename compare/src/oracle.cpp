// The Embree coverage oracle: the dump's micropolygons in raster space, one ray per sample,
// every sample classified. See oracle.h and docs/verification.md.
#include "reyes/compare/oracle.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "oracle_internal.h"
#include "reyes/core/dice.h"
#include "reyes/core/fixed_point.h"
#include "reyes/core/grid.h"
#include "reyes/core/records.h"
#include "reyes/core/sampler.h"

namespace reyes {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr uint8_t kCategoryMask = 0x0f;
constexpr uint8_t kCoveredFlag = 0x40;  // the rasterizer covered the sample (for the map)

// Raster vertices of every grid vertex, in the dump's precision.
template <typename T>
std::vector<oracle_detail::RasterPoint> raster_points(const StageData& d) {
  const CameraT<T> cam = d.info.camera.as<T>();
  const size_t n = d.P.size() / 3;
  std::vector<oracle_detail::RasterPoint> out(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Vec3<T> P(T(d.P[i * 3]), T(d.P[i * 3 + 1]), T(d.P[i * 3 + 2]));
      RasterVertex<T> rv = make_raster_vertex(cam, P);
      out[i] = {rv.p.x, rv.p.y, double(rv.z), rv.valid};
    }
  });
  return out;
}

}  // namespace

namespace oracle_detail {

std::vector<RasterPoint> dump_raster_points(const StageData& d) {
  return d.info.precision == "double" ? raster_points<double>(d) : raster_points<float>(d);
}

void micropolygon_corners(const StageData& d, uint32_t grid, uint32_t mp, int corner[4]) {
  const GridHeader& h = d.grids[grid];
  uint32_t idx[4];
  micropolygon_corner_indices(h.nu, mp, idx);
  for (int q = 0; q < 4; ++q) corner[q] = int(h.vertex_offset + idx[q]);
}

int corner_triangle(const RasterPoint corner[4], bool sides_one, bool flip, int tri,
                    EdgeTriangle& t, int idx[3]) {
  triangle_corners(tri, flip, idx);  // the rasterizer's winding (rasterize.h)
  FixedPoint2 p[3];
  for (int k = 0; k < 3; ++k) p[k] = {corner[idx[k]].x, corner[idx[k]].y};
  const int64_t area = edge_function(p[0], p[1], p[2].x, p[2].y);
  if (area == 0) return 1;
  if (area < 0 && sides_one) return 2;
  setup_triangle(p[0], p[1], p[2], sides_one, t);
  return 0;
}

namespace {

// The micropolygon's corners at every key, in T.
template <int K, typename T>
void key_corners(const StageData& d, uint32_t grid, uint32_t mp, Vec3<T> (&P)[4][K]) {
  const GridHeader& h = d.grids[grid];
  uint32_t idx[4];
  micropolygon_corner_indices(h.nu, mp, idx);
  const size_t vertices = d.P.size() / 3;
  for (int q = 0; q < 4; ++q)
    for (int k = 0; k < K; ++k) {
      const size_t vi = h.vertex_offset + idx[q];
      const double* src = k == 0 ? &d.P[vi * 3] : &d.P_later[(size_t(k - 1) * vertices + vi) * 3];
      P[q][k] = Vec3<T>(T(src[0]), T(src[1]), T(src[2]));
    }
}

template <int K, typename T>
void moving_corner_points(const StageData& d, uint32_t grid, uint32_t mp, const SampleView& v,
                          RasterPoint out[4]) {
  Vec3<T> P[4][K];
  key_corners<K>(d, grid, mp, P);
  RasterVertex<T> c[4];
  moving_corners<K>(d.info.camera.as<T>(), d.info.motion, P, v.tl, c);
  for (int q = 0; q < 4; ++q) out[q] = {c[q].p.x, c[q].p.y, double(c[q].z), c[q].valid};
}

// Whether the moving rasterizer sampled the micropolygon at all (moving_region).
template <int K, typename T>
bool moving_valid(const StageData& d, uint32_t grid, uint32_t mp) {
  Vec3<T> P[4][K];
  key_corners<K>(d, grid, mp, P);
  T x0, y0, x1, y1;
  return moving_region<K>(d.info.camera.as<T>(), P, x0, y0, x1, y1);
}

// Calls fn.template operator()<K>() with the dump's compiled key count.
template <typename Fn>
auto with_slots(const StageData& d, Fn&& fn) {
  switch (d.info.motion_slots()) {
    case 1:
      return fn(std::integral_constant<int, 1>());
    case 2:
      return fn(std::integral_constant<int, 2>());
    default:
      return fn(std::integral_constant<int, 4>());
  }
}

}  // namespace

CornerSource::CornerSource(const StageData& d)
    : d_(d),
      moving_(d.info.motion.count > 1 || d.info.camera.has_lens()),
      is_float_(d.info.precision != "double") {
  target_.width = d.info.width;
  target_.height = d.info.height;
  target_.sampler = d.info.sampler;
  target_.near_clip = float(d.info.camera.near_clip);
  target_.far_clip = float(std::fmin(d.info.camera.far_clip, 3.0e38));
  target_.rasterizer = d.info.rasterizer;
  if (!moving_) {
    points_ = dump_raster_points(d);
    return;
  }
  const uint64_t n = time_lens_count(d.info.sampler, d.info.width, d.info.height);
  time_lens_.resize(size_t(n) * 3);
  tbb::parallel_for(uint64_t(0), n, [&](uint64_t i) {
    const SampleTimeLens e = time_lens_entry(d.info.sampler, d.info.width, i);
    time_lens_[size_t(i) * 3] = e.time;
    time_lens_[size_t(i) * 3 + 1] = e.lens_x;
    time_lens_[size_t(i) * 3 + 2] = e.lens_y;
  });
  target_.time_lens = time_lens_.data();
}

bool CornerSource::micropolygon_valid(uint32_t grid, uint32_t mp) const {
  if (moving_)
    return with_slots(d_, [&](auto k) {
      return is_float_ ? moving_valid<decltype(k)::value, float>(d_, grid, mp)
                       : moving_valid<decltype(k)::value, double>(d_, grid, mp);
    });
  int c[4];
  micropolygon_corners(d_, grid, mp, c);
  for (int k = 0; k < 4; ++k)
    if (!points_[size_t(c[k])].valid) return false;
  return true;
}

void CornerSource::corners(uint32_t grid, uint32_t mp, const SampleView& v,
                           RasterPoint out[4]) const {
  if (moving_) {
    with_slots(d_, [&](auto k) {
      if (is_float_)
        moving_corner_points<decltype(k)::value, float>(d_, grid, mp, v, out);
      else
        moving_corner_points<decltype(k)::value, double>(d_, grid, mp, v, out);
    });
    return;
  }
  int c[4];
  micropolygon_corners(d_, grid, mp, c);
  for (int q = 0; q < 4; ++q) out[q] = points_[size_t(c[q])];
}

SampleView CornerSource::view(int px, int py, int s) const {
  SampleView v;
  v.px = px, v.py = py, v.s = s;
  int32_t sx, sy;
  sample_position(d_.info.sampler, px, py, s, sx, sy);
  v.sx = sx, v.sy = sy;
  v.tl = moving_ ? sample_time_lens(target_, px, py, s) : SampleTimeLens{0, 0, 0};
  return v;
}

// Distance in fixed-point units from (sx, sy) to the nearest edge line of t, and whether it is
// within `band` units, decided exactly: e^2 <= band^2 * |edge|^2 in 128-bit integers.
double edge_distance(const EdgeTriangle& t, int64_t sx, int64_t sy, int64_t band, bool& in_band) {
  double best = 1e300;
  in_band = false;
  for (int k = 0; k < 3; ++k) {
    const FixedPoint2 a = t.v[(k + 1) % 3], b = t.v[(k + 2) % 3];
    const int64_t e = edge_function(a, b, sx, sy);
    const int64_t dx = b.x - a.x, dy = b.y - a.y;
    const __int128 e2 = __int128(e) * e;
    const __int128 l2 = __int128(dx) * dx + __int128(dy) * dy;
    if (e2 <= __int128(band) * band * l2) in_band = true;
    const double dist =
        std::fabs(double(e)) / std::sqrt(double(dx) * double(dx) + double(dy) * double(dy));
    best = std::min(best, dist);
  }
  return best;
}

}  // namespace oracle_detail

using namespace oracle_detail;

const char* oracle_category_name(OracleCategory c) {
  switch (c) {
    case OracleCategory::kAgree:
      return "agree";
    case OracleCategory::kHole:
      return "hole";
    case OracleCategory::kOverCoverage:
      return "over_coverage";
    case OracleCategory::kWrongWinner:
      return "wrong_winner";
    case OracleCategory::kDepthMismatch:
      return "depth_mismatch";
    case OracleCategory::kDepthTie:
      return "depth_tie";
  }
  return "?";
}

uint64_t OracleResult::gated(OracleCategory c) const {
  const int i = int(c);
  if (c == OracleCategory::kAgree) return 0;
  // A tie is gated unless explained: in the edge band (Embree's float arithmetic decided a
  // sample on an edge) or where both micropolygons own the sample and the smaller key won.
  if (c == OracleCategory::kDepthTie) return ties_unexplained + rule_violations[size_t(i)];
  return count[size_t(i)] - edge_band[size_t(i)] + rule_violations[size_t(i)];
}

uint64_t OracleResult::gated_mismatches() const {
  uint64_t n = 0;
  for (int c = 1; c < kOracleCategoryCount; ++c) n += gated(OracleCategory(c));
  return n;
}

namespace {

struct Classifier {
  const StageData& d;
  const CornerSource& corners;
  const std::vector<uint32_t>& grid_leaf_hash;
  const OracleOptions& opt;
  bool is_float;
  float near_clip, far_clip;

  // Triangle `tri` of micropolygon (grid, mp) as the rasterizer set it up for this sample, and
  // its vertices' depths; false when it was not kept.
  bool triangle(uint32_t grid, uint32_t mp, int tri, const SampleView& v, EdgeTriangle& t,
                double z[3]) const {
    const GridHeader& h = d.grids[grid];
    RasterPoint c[4];
    corners.corners(grid, mp, v, c);
    if (!(c[0].valid && c[1].valid && c[2].valid && c[3].valid)) return false;
    int idx[3];
    if (corner_triangle(c, (h.flags & kGridSidesOne) != 0, (h.flags & kGridFlipNormal) != 0, tri, t,
                        idx) != 0)
      return false;
    for (int k = 0; k < 3; ++k) z[k] = c[idx[k]].z;
    return true;
  }

  // Exact key of triangle (grid, mp, tri) at the sample, as the rasterizer computes it;
  // false when the triangle does not own the sample or the depth is clipped.
  bool exact_key(uint32_t grid, uint32_t mp, int tri, const SampleView& v, uint64_t& key) const {
    EdgeTriangle t;
    double zv[3];
    if (!triangle(grid, mp, tri, v, t, zv)) return false;
    if (v.sx < t.min_x || v.sx > t.max_x || v.sy < t.min_y || v.sy > t.max_y) return false;
    int64_t e[3];
    if (!triangle_covers(t, v.sx, v.sy, e)) return false;
    float z;
    if (is_float) {
      const float z3[3] = {float(zv[0]), float(zv[1]), float(zv[2])};
      z = interpolate(t, e, z3);
    } else {
      const double zd = interpolate(t, e, zv);
      if (zd < double(near_clip) || zd > double(far_clip)) return false;
      z = float(zd);
    }
    if (z < near_clip || z > far_clip) return false;
    key = visibility_key(z, micropolygon_id(grid_leaf_hash[grid], mp));
    return true;
  }

  bool mp_owns(uint32_t grid, uint32_t mp, const SampleView& v) const {
    uint64_t k;
    return exact_key(grid, mp, 0, v, k) || exact_key(grid, mp, 1, v, k);
  }

  // Does micropolygon (grid, mp) own the sample with exactly this key (its depth there and its
  // id)? A winner whose key is another micropolygon's holds a colour that is not the visible one.
  bool mp_has_key(uint32_t grid, uint32_t mp, const SampleView& v, uint64_t key) const {
    uint64_t k;
    return (exact_key(grid, mp, 0, v, k) && k == key) || (exact_key(grid, mp, 1, v, k) && k == key);
  }

  void band_of_tri(uint32_t grid, uint32_t mp, int tri, const SampleView& v, double& dist,
                   bool& in_band) const {
    EdgeTriangle t;
    double z[3];
    if (!triangle(grid, mp, tri, v, t, z)) return;
    bool b;
    dist = std::min(dist, edge_distance(t, v.sx, v.sy, opt.edge_band_units, b));
    in_band = in_band || b;
  }
  // Nearest edge of an involved triangle; both triangles of the rasterizer's micropolygon.
  void band_of_mp(uint32_t grid, uint32_t mp, const SampleView& v, double& dist,
                  bool& in_band) const {
    for (int tri = 0; tri < 2; ++tri) band_of_tri(grid, mp, tri, v, dist, in_band);
  }
};

// The dump's micropolygons as the rasterizer saw them.
// One thread's tallies.
struct OracleTally {
  std::array<uint64_t, kOracleCategoryCount> count{}, band{}, viol{};
  uint64_t illegal = 0, ties_overlap = 0, ties_unexplained = 0;
  double max_agree = 0;
  std::vector<OracleExample> examples;
};

// The dump's micropolygons as the rasterizer saw them: the kept triangles and their vertex
// indices (into the dump's vertices). A static frame skips and counts guard-band, zero-area and
// Sides-1 back-facing triangles once (raster-space geometry); a moving one keeps every triangle
// of every sampled micropolygon (orientation and area change per sample; the tracer decides).
OracleGeometry collect_triangles(const StageData& d, const CornerSource& cs, OracleResult& res) {
  OracleGeometry g;
  g.grid_leaf_hash.resize(d.grids.size());
  const SampleView any{0, 0, 0, 0, 0, {0, 0, 0}};
  for (uint32_t gi = 0; gi < d.grids.size(); ++gi) {
    const GridHeader& h = d.grids[gi];
    const LeafRecord& leaf = d.leaves[h.leaf_index];
    g.grid_leaf_hash[gi] = leaf_hash(leaf.prim_id, leaf.u0, leaf.u1, leaf.v0, leaf.v1);
    const uint32_t mps = grid_micropolygon_count(h.nu, h.nv);
    res.micropolygons += mps;
    const bool sides_one = (h.flags & kGridSidesOne) != 0, flip = (h.flags & kGridFlipNormal) != 0;
    for (uint32_t m = 0; m < mps; ++m) {
      if (!cs.micropolygon_valid(gi, m)) {
        ++res.skipped_guard_band;
        continue;
      }
      int c[4];
      micropolygon_corners(d, gi, m, c);
      RasterPoint rc[4];
      if (!cs.moving()) cs.corners(gi, m, any, rc);
      for (int tri = 0; tri < 2; ++tri) {
        int idx[3];
        if (cs.moving()) {
          triangle_corners(tri, flip, idx);
        } else {
          EdgeTriangle t;
          const int r = corner_triangle(rc, sides_one, flip, tri, t, idx);
          if (r == 1) {
            ++res.degenerate;
            continue;
          }
          if (r == 2) {
            ++res.culled_backfacing;
            continue;
          }
        }
        g.tris.push_back({gi, m, uint8_t(tri)});
        for (int k = 0; k < 3; ++k) g.index.push_back(uint32_t(c[idx[k]]));
      }
    }
  }
  res.triangles = g.tris.size();
  return g;
}

// Static frames: an Embree scene (robust, high quality) of the triangles in raster space: each
// vertex at (X/256, Y/256, z) with X, Y the fixed-point values the rasterizer used, so Embree
// sees the very triangles the rasterizer saw; rays along +z from each sample.
class StaticTracer {
 public:
  StaticTracer(RTCDevice device, const CornerSource& cs, const OracleGeometry& g)
      : tris_(g.tris), near_(cs.target().near_clip), far_(cs.target().far_clip) {
    scene_.reset(rtcNewScene(device));
    rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_HIGH);
    const std::vector<RasterPoint>& rp = cs.static_points();
    if (!g.tris.empty()) {
      const GeometryHandle handle(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
      RTCGeometry geom = handle.get();
      rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
      float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), rp.size()));
      for (size_t i = 0; i < rp.size(); ++i) {
        // Exact for |X| < 2^24 fixed-point units (65536 px); see docs/verification.md.
        const RasterPoint& p = rp[i];
        vb[i * 3 + 0] = p.valid ? float(double(p.x) / kSubpixel) : 0.0f;
        vb[i * 3 + 1] = p.valid ? float(double(p.y) / kSubpixel) : 0.0f;
        vb[i * 3 + 2] = p.valid ? float(p.z) : 0.0f;
      }
      uint32_t* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), g.tris.size()));
      std::copy(g.index.begin(), g.index.end(), ib);
      rtcCommitGeometry(geom);
      rtcAttachGeometry(scene_.get(), geom);
    }
    rtcCommitScene(scene_.get());
  }
  StaticTracer(const StaticTracer&) = delete;
  StaticTracer& operator=(const StaticTracer&) = delete;

  void trace(const SampleView* v, int n, EmbreeHit* out) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int k = 0; k < 16; ++k) {
      valid[k] = k < n ? -1 : 0;
      const SampleView& s = v[k < n ? k : 0];
      oracle_detail::set_ray_lane(rh, k, float(s.sx) / float(kSubpixel),
                                  float(s.sy) / float(kSubpixel), 0.0f, 0.0f, near_, far_, 0.0f);
    }
    rtcIntersect16(valid, scene_.get(), &ctx, &rh);
    for (int k = 0; k < n; ++k) {
      out[k] = EmbreeHit{rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID, 0.0f, {~0u, ~0u, 0}};
      if (!out[k].hit) continue;
      out[k].depth = rh.ray.tfar[k];
      out[k].tri = tris_[rh.hit.primID[k]];
    }
  }

 private:
  SceneHandle scene_;
  const std::vector<TriangleRef>& tris_;
  float near_, far_;
};

// Classifies one sample: the rasterizer's record against Embree's hit, the exact fill rule for
// every winner and in the edge band.
void classify_sample(const Classifier& cl, const StageData& d, const OracleOptions& opt, size_t si,
                     const SampleView& v, const EmbreeHit& e, OracleTally& L, uint8_t* flags) {
  const SampleDumpRecord& smp = d.samples[si];
  const bool r_hit = smp.key != kEmptyKey;
  const bool r_ok = r_hit && smp.grid < d.grids.size() &&
                    smp.mp < grid_micropolygon_count(d.grids[smp.grid].nu, d.grids[smp.grid].nv);
  OracleCategory cat = OracleCategory::kAgree;
  const float zr = r_hit ? key_depth(smp.key) : 0.0f;
  double rel = 0;
  if (r_hit && e.hit)
    rel = std::fabs(double(zr) - double(e.depth)) / std::max(double(zr), double(e.depth));
  if (r_hit && !e.hit) {
    cat = OracleCategory::kOverCoverage;
  } else if (!r_hit && e.hit) {
    cat = OracleCategory::kHole;
  } else if (r_hit && e.hit) {
    const bool same = smp.grid == e.tri.grid && smp.mp == e.tri.mp;
    bool close = rel <= opt.depth_tolerance;
    // Moving frames: Embree takes the first hit along the ray (perspective-correct depth), the
    // rasterizer the least screen-interpolated depth. For surfaces this close their orders can
    // differ; a winner no deeper than Embree's hit in the rasterizer's own depth is a tie.
    if (!same && !close && cl.corners.moving() && zr <= e.depth &&
        rel <= opt.moving_order_tolerance)
      close = true;
    if (same)
      cat = close ? OracleCategory::kAgree : OracleCategory::kDepthMismatch;
    else
      cat = close ? OracleCategory::kDepthTie : OracleCategory::kWrongWinner;
    if (cat == OracleCategory::kAgree) L.max_agree = std::max(L.max_agree, rel);
  }
  // Every rasterizer winner must own its sample under the exact fill rule, with the key the
  // sample holds.
  const bool owns = r_ok && cl.mp_owns(smp.grid, smp.mp, v);
  const bool illegal = r_hit && (!owns || !cl.mp_has_key(smp.grid, smp.mp, v, smp.key));
  if (illegal) {
    ++L.illegal;
    if (cat == OracleCategory::kAgree || cat == OracleCategory::kDepthTie)
      cat = owns ? OracleCategory::kWrongWinner : OracleCategory::kOverCoverage;
  }
  bool in_band = false, violation = illegal, unexplained_tie = false;
  double dist = 1e300;
  if (cat != OracleCategory::kAgree) {
    if (r_ok) cl.band_of_mp(smp.grid, smp.mp, v, dist, in_band);
    if (e.hit) cl.band_of_tri(e.tri.grid, e.tri.mp, e.tri.tri, v, dist, in_band);
    if (in_band && e.hit && !violation &&
        (cat == OracleCategory::kHole || cat == OracleCategory::kWrongWinner ||
         cat == OracleCategory::kDepthTie)) {
      // Does the triangle Embree hit own the sample exactly, with a smaller key?
      uint64_t k2;
      if (cl.exact_key(e.tri.grid, e.tri.mp, e.tri.tri, v, k2) && k2 < smp.key) violation = true;
    }
    if (cat == OracleCategory::kDepthTie && !in_band && !violation) {
      // Away from every edge a tie needs a reason: Embree's triangle owns the sample too
      // (coincident, intersecting or folded surfaces) and the rasterizer kept the smaller key
      // of the two. Else it hides an error.
      uint64_t k2;
      const bool both_own = cl.exact_key(e.tri.grid, e.tri.mp, e.tri.tri, v, k2);
      if (both_own && k2 < smp.key) {
        violation = true;
      } else if (both_own) {
        ++L.ties_overlap;
      } else {
        ++L.ties_unexplained;
        unexplained_tie = true;
      }
    }
  }
  L.count[size_t(cat)]++;
  if (in_band) L.band[size_t(cat)]++;
  // An illegal winner outside the band is already gated as a mismatch.
  if (violation && (in_band || cat == OracleCategory::kDepthTie)) L.viol[size_t(cat)]++;
  if (flags)
    *flags = uint8_t(uint8_t(cat) | (in_band ? kOracleEdgeBand : 0) |
                     (violation || unexplained_tie ? kOracleRuleViolation : 0) |
                     (r_hit ? kCoveredFlag : 0));
  if (cat == OracleCategory::kAgree) return;
  size_t have = 0;
  for (const OracleExample& ex : L.examples) have += ex.category == cat;
  if (have >= opt.max_examples) return;
  OracleExample ex{};
  ex.sample = si;
  ex.px = v.px;
  ex.py = v.py;
  ex.s = v.s;
  ex.category = cat;
  ex.edge_band = in_band;
  ex.rule_violation = violation;
  ex.raster_grid = r_hit ? smp.grid : ~0u;
  ex.raster_mp = r_hit ? smp.mp : ~0u;
  ex.embree_grid = e.tri.grid;
  ex.embree_mp = e.tri.mp;
  ex.embree_tri = e.hit ? e.tri.tri : ~0u;
  ex.raster_depth = zr;
  ex.embree_depth = e.depth;
  ex.edge_distance_units = dist;
  L.examples.push_back(ex);
}

// Adds the threads' tallies to the result, keeping max_examples per category in sample order.
void merge_tallies(const tbb::enumerable_thread_specific<OracleTally>& tallies,
                   const OracleOptions& opt, OracleResult& res) {
  for (const OracleTally& L : tallies) {
    for (int c = 0; c < kOracleCategoryCount; ++c) {
      res.count[size_t(c)] += L.count[size_t(c)];
      res.edge_band[size_t(c)] += L.band[size_t(c)];
      res.rule_violations[size_t(c)] += L.viol[size_t(c)];
    }
    res.illegal_winners += L.illegal;
    res.ties_overlap += L.ties_overlap;
    res.ties_unexplained += L.ties_unexplained;
    res.max_depth_error_agree = std::max(res.max_depth_error_agree, L.max_agree);
    res.examples.insert(res.examples.end(), L.examples.begin(), L.examples.end());
  }
  std::sort(res.examples.begin(), res.examples.end(),
            [](const OracleExample& a, const OracleExample& b) {
              return a.category != b.category ? a.category < b.category : a.sample < b.sample;
            });
  std::vector<OracleExample> kept;
  for (const OracleExample& ex : res.examples) {
    size_t have = 0;
    for (const OracleExample& k : kept) have += k.category == ex.category;
    if (have < opt.max_examples) kept.push_back(ex);
  }
  res.examples.swap(kept);
}

// Traces every sample (rows in parallel, packets of 16 consecutive samples of a row) and
// classifies it.
template <typename Tracer>
void trace_and_classify(const StageData& d, const CornerSource& cs, const Tracer& tracer,
                        const Classifier& cl, const OracleOptions& opt, OracleResult& res,
                        tbb::enumerable_thread_specific<OracleTally>& tallies) {
  const int spp = res.spp;
  const size_t row_samples = size_t(d.info.width) * size_t(spp);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, d.info.height), [&](const tbb::blocked_range<int>& rows) {
        OracleTally& L = tallies.local();
        SampleView views[16];
        EmbreeHit hits[16];
        for (int py = rows.begin(); py != rows.end(); ++py) {
          const size_t row0 = size_t(py) * row_samples;
          for (size_t c0 = 0; c0 < row_samples; c0 += 16) {
            const int n = int(std::min<size_t>(16, row_samples - c0));
            for (int k = 0; k < n; ++k) {
              const size_t local = c0 + size_t(k);
              views[k] = cs.view(int(local / size_t(spp)), py, int(local % size_t(spp)));
            }
            tracer.trace(views, n, hits);
            for (int k = 0; k < n; ++k) {
              const size_t si = row0 + c0 + size_t(k);
              classify_sample(cl, d, opt, si, views[k], hits[k], L,
                              opt.keep_sample_categories ? &res.sample_flags[si] : nullptr);
            }
          }
        }
      });
}

}  // namespace

OracleResult run_oracle(const StageData& d, const OracleOptions& opt) {
  const auto t_start = Clock::now();
  OracleResult res;
  const FrameInfo& info = d.info;
  res.width = info.width;
  res.height = info.height;
  res.spp = info.sampler.spp();
  res.samples = d.samples.size();
  res.motion_keys = info.motion.count;
  if (info.rasterizer == Rasterizer::kNearest) {
    res.applicable = false;
    res.note =
        "the nearest rasterizer fills whole pixels by design; the oracle checks the "
        "bounding-box rasterizer only";
    return res;
  }
  const CornerSource cs(d);
  res.moving = cs.moving();
  OracleGeometry g = collect_triangles(d, cs, res);
  const auto t_build = Clock::now();
  const DeviceHandle device(rtcNewDevice(nullptr));
  if (!device) throw std::runtime_error("oracle: cannot create an Embree device");
  const Classifier cl{d,
                      cs,
                      g.grid_leaf_hash,
                      opt,
                      info.precision != "double",
                      cs.target().near_clip,
                      cs.target().far_clip};
  if (opt.keep_sample_categories) res.sample_flags.assign(d.samples.size(), 0);
  tbb::enumerable_thread_specific<OracleTally> tallies;
  if (cs.moving()) {
    const MovingTracer tracer(device.get(), d, cs, g);
    res.build_ms = ms_since(t_build);
    const auto t_trace = Clock::now();
    trace_and_classify(d, cs, tracer, cl, opt, res, tallies);
    res.trace_ms = ms_since(t_trace);
  } else {
    const StaticTracer tracer(device.get(), cs, g);
    res.build_ms = ms_since(t_build);
    const auto t_trace = Clock::now();
    trace_and_classify(d, cs, tracer, cl, opt, res, tallies);
    res.trace_ms = ms_since(t_trace);
  }
  merge_tallies(tallies, opt, res);
  res.total_ms = ms_since(t_start);
  return res;
}

// ---- maps -----------------------------------------------------------------------------------

namespace {

// Map code per pixel: the worst category among its samples.
// 0 agree/empty, 7 agree/covered, 6 edge band only, 5 depth tie, 4 depth, 1 hole, 2 over,
// 3 wrong winner; severity order below.
int severity(int code) {
  switch (code) {
    case 3:
      return 7;
    case 2:
      return 6;
    case 1:
      return 5;
    case 4:
      return 4;
    case 6:
      return 3;
    case 5:
      return 2;
    case 7:
      return 1;
    default:
      return 0;
  }
}

std::vector<int> pixel_codes(const OracleResult& r, std::vector<int>* mismatches,
                             std::vector<int>* gated) {
  const size_t pixels = size_t(r.width) * size_t(r.height);
  std::vector<int> codes(pixels, 0);
  if (mismatches) mismatches->assign(pixels, 0);
  if (gated) gated->assign(pixels, 0);
  if (r.sample_flags.empty()) return codes;
  for (size_t p = 0; p < pixels; ++p) {
    int best = 0;
    for (int s = 0; s < r.spp; ++s) {
      const uint8_t f = r.sample_flags[p * size_t(r.spp) + size_t(s)];
      const int cat = f & kCategoryMask;
      int code;
      if (cat == 0)
        code = (f & kCoveredFlag) ? 7 : 0;
      else if (cat == 5)
        code = (f & kOracleRuleViolation) ? 3 : 5;  // a gated tie shows as a wrong winner
      else if ((f & kOracleEdgeBand) && !(f & kOracleRuleViolation))
        code = 6;
      else
        code = cat;
      if (cat != 0) {
        if (mismatches) (*mismatches)[p]++;
        if (gated && code >= 1 && code <= 4) (*gated)[p]++;
      }
      if (severity(code) > severity(best)) best = code;
    }
    codes[p] = best;
  }
  return codes;
}

}  // namespace

Image oracle_category_image(const OracleResult& r) {
  std::vector<int> mism, gated;
  std::vector<int> codes = pixel_codes(r, &mism, &gated);
  Image img(r.width, r.height, {"category", "gated", "mismatches"});
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t p = size_t(y) * size_t(r.width) + size_t(x);
      img.at(x, y, 0) = float(codes[p]);
      img.at(x, y, 1) = float(gated[p]);
      img.at(x, y, 2) = float(mism[p]);
    }
  img.metadata["reyes:legend"] = oracle_legend();
  return img;
}

std::vector<unsigned char> oracle_category_rgb(const OracleResult& r) {
  static const unsigned char colour[8][3] = {
      {0, 0, 0},       // 0 agree, empty
      {255, 0, 0},     // 1 hole
      {40, 110, 255},  // 2 over-coverage
      {255, 0, 255},   // 3 wrong winner
      {255, 220, 0},   // 4 depth mismatch
      {0, 120, 0},     // 5 depth tie
      {0, 170, 170},   // 6 edge band (consistent with the fill rule)
      {70, 70, 70},    // 7 agree, covered
  };
  std::vector<int> codes = pixel_codes(r, nullptr, nullptr);
  std::vector<unsigned char> rgb(codes.size() * 3);
  for (size_t p = 0; p < codes.size(); ++p)
    for (int c = 0; c < 3; ++c) rgb[p * 3 + size_t(c)] = colour[codes[p]][c];
  return rgb;
}

std::string oracle_legend() {
  return "black = empty (agree), dark grey = covered (agree), red = hole, blue = "
         "over-coverage, magenta = wrong winner (or an unexplained depth tie), yellow = depth "
         "mismatch, green = depth tie explained by the edge band or by overlapping surfaces "
         "(not gated), cyan = edge band consistent with the fill rule (not gated)";
}

}  // namespace reyes
