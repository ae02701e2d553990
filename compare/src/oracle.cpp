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

#include "oracle_internal.h"
#include "reyes/core/dice.h"
#include "reyes/core/fixed_point.h"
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

struct TriangleRef {
  uint32_t grid, mp;
  uint8_t tri;
};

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
  const int row = h.nu + 1;
  const int i = int(mp % h.nu), j = int(mp / h.nu);
  const int base = j * row + i;
  corner[0] = int(h.vertex_offset) + base;
  corner[1] = corner[0] + 1;
  corner[2] = corner[0] + row + 1;
  corner[3] = corner[0] + row;
}

// Triangle `tri` of a micropolygon exactly as rasterize_micropolygon sets it up.
// Returns 0 when kept, 1 when degenerate, 2 when culled (Sides 1 back-facing).
int micropolygon_triangle(const StageData& d, const std::vector<RasterPoint>& rp, uint32_t grid,
                          uint32_t mp, int tri, EdgeTriangle& t, int vertex[3]) {
  const GridHeader& h = d.grids[grid];
  const bool sides_one = (h.flags & kGridSidesOne) != 0;
  const bool flip = (h.flags & kGridFlipNormal) != 0;
  int c[4];
  micropolygon_corners(d, grid, mp, c);
  int idx[3] = {0, tri == 0 ? 1 : 2, tri == 0 ? 2 : 3};
  if (flip) std::swap(idx[1], idx[2]);
  FixedPoint2 p[3];
  for (int k = 0; k < 3; ++k) {
    vertex[k] = c[idx[k]];
    p[k] = {rp[size_t(vertex[k])].x, rp[size_t(vertex[k])].y};
  }
  const int64_t area = edge_function(p[0], p[1], p[2].x, p[2].y);
  if (area == 0) return 1;
  if (area < 0 && sides_one) return 2;
  setup_triangle(p[0], p[1], p[2], sides_one, t);
  return 0;
}

bool micropolygon_valid(const StageData& d, const std::vector<RasterPoint>& rp, uint32_t grid,
                        uint32_t mp) {
  int c[4];
  micropolygon_corners(d, grid, mp, c);
  for (int k = 0; k < 4; ++k)
    if (!rp[size_t(c[k])].valid) return false;
  return true;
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
  const std::vector<RasterPoint>& rp;
  const std::vector<TriangleRef>& tris;
  const std::vector<uint32_t>& grid_leaf_hash;
  const OracleOptions& opt;
  bool is_float;
  float near_clip, far_clip;

  // Exact key of triangle (grid, mp, tri) at the sample, as the rasterizer computes it;
  // false when the triangle does not own the sample or the depth is clipped.
  bool exact_key(uint32_t grid, uint32_t mp, int tri, int64_t sx, int64_t sy, uint64_t& key) const {
    EdgeTriangle t;
    int v[3];
    if (micropolygon_triangle(d, rp, grid, mp, tri, t, v) != 0) return false;
    if (sx < t.min_x || sx > t.max_x || sy < t.min_y || sy > t.max_y) return false;
    int64_t e[3];
    if (!triangle_covers(t, sx, sy, e)) return false;
    float z;
    if (is_float) {
      const float z3[3] = {float(rp[size_t(v[0])].z), float(rp[size_t(v[1])].z),
                           float(rp[size_t(v[2])].z)};
      z = interpolate(t, e, z3);
    } else {
      const double z3[3] = {rp[size_t(v[0])].z, rp[size_t(v[1])].z, rp[size_t(v[2])].z};
      const double zd = interpolate(t, e, z3);
      if (zd < double(near_clip) || zd > double(far_clip)) return false;
      z = float(zd);
    }
    if (z < near_clip || z > far_clip) return false;
    key = visibility_key(z, micropolygon_id(grid_leaf_hash[grid], mp));
    return true;
  }

  bool mp_owns(uint32_t grid, uint32_t mp, int64_t sx, int64_t sy) const {
    uint64_t k;
    return exact_key(grid, mp, 0, sx, sy, k) || exact_key(grid, mp, 1, sx, sy, k);
  }

  // Does micropolygon (grid, mp) own the sample with exactly this key (its depth there and its
  // id)? A winner whose key is another micropolygon's holds a colour that is not the visible one.
  bool mp_has_key(uint32_t grid, uint32_t mp, int64_t sx, int64_t sy, uint64_t key) const {
    uint64_t k;
    return (exact_key(grid, mp, 0, sx, sy, k) && k == key) ||
           (exact_key(grid, mp, 1, sx, sy, k) && k == key);
  }

  // Nearest edge of an involved triangle; both triangles of the rasterizer's micropolygon.
  void band_of_mp(uint32_t grid, uint32_t mp, int64_t sx, int64_t sy, double& dist,
                  bool& in_band) const {
    for (int tri = 0; tri < 2; ++tri) {
      EdgeTriangle t;
      int v[3];
      if (micropolygon_triangle(d, rp, grid, mp, tri, t, v) != 0) continue;
      bool b;
      dist = std::min(dist, edge_distance(t, sx, sy, opt.edge_band_units, b));
      in_band = in_band || b;
    }
  }
  void band_of_tri(uint32_t grid, uint32_t mp, int tri, int64_t sx, int64_t sy, double& dist,
                   bool& in_band) const {
    EdgeTriangle t;
    int v[3];
    if (micropolygon_triangle(d, rp, grid, mp, tri, t, v) != 0) return;
    bool b;
    dist = std::min(dist, edge_distance(t, sx, sy, opt.edge_band_units, b));
    in_band = in_band || b;
  }
};

}  // namespace

OracleResult run_oracle(const StageData& d, const OracleOptions& opt) {
  const auto t_start = Clock::now();
  OracleResult res;
  const FrameInfo& info = d.info;
  res.width = info.width;
  res.height = info.height;
  res.spp = info.sampler.spp();
  res.samples = d.samples.size();
  if (info.rasterizer == Rasterizer::kNearest) {
    res.applicable = false;
    res.note =
        "the nearest rasterizer fills whole pixels by design; the oracle checks the "
        "bounding-box rasterizer only";
    return res;
  }
  const bool is_float = info.precision != "double";
  const float near_clip = float(info.camera.near_clip);
  const float far_clip = float(std::fmin(info.camera.far_clip, 3.0e38));

  // Raster vertices and the kept triangles.
  const std::vector<RasterPoint> rp = dump_raster_points(d);
  std::vector<uint32_t> grid_leaf_hash(d.grids.size());
  std::vector<TriangleRef> tris;
  std::vector<uint32_t> index;
  for (uint32_t g = 0; g < d.grids.size(); ++g) {
    const GridHeader& h = d.grids[g];
    const LeafRecord& leaf = d.leaves[h.leaf_index];
    grid_leaf_hash[g] = leaf_hash(leaf.prim_id, leaf.u0, leaf.u1, leaf.v0, leaf.v1);
    const uint32_t mps = uint32_t(h.nu) * h.nv;
    res.micropolygons += mps;
    for (uint32_t m = 0; m < mps; ++m) {
      if (!micropolygon_valid(d, rp, g, m)) {
        ++res.skipped_guard_band;
        continue;
      }
      for (int tri = 0; tri < 2; ++tri) {
        EdgeTriangle t;
        int v[3];
        const int r = micropolygon_triangle(d, rp, g, m, tri, t, v);
        if (r == 1) {
          ++res.degenerate;
          continue;
        }
        if (r == 2) {
          ++res.culled_backfacing;
          continue;
        }
        tris.push_back({g, m, uint8_t(tri)});
        for (int k = 0; k < 3; ++k) index.push_back(uint32_t(v[k]));
      }
    }
  }
  res.triangles = tris.size();

  // Embree scene: one vertex buffer per motion key (one key until motion blur arrives).
  const auto t_build = Clock::now();
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("oracle: cannot create an Embree device");
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  if (!tris.empty()) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    const int keys = res.motion_keys;
    rtcSetGeometryTimeStepCount(geom, unsigned(keys));
    for (int key = 0; key < keys; ++key) {
      float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX,
                                                              unsigned(key), RTC_FORMAT_FLOAT3,
                                                              3 * sizeof(float), rp.size()));
      for (size_t i = 0; i < rp.size(); ++i) {
        // Exact for |X| < 2^24 fixed-point units (65536 px); see docs/verification.md.
        vb[i * 3 + 0] = rp[i].valid ? float(double(rp[i].x) / kSubpixel) : 0.0f;
        vb[i * 3 + 1] = rp[i].valid ? float(double(rp[i].y) / kSubpixel) : 0.0f;
        vb[i * 3 + 2] = rp[i].valid ? float(rp[i].z) : 0.0f;
      }
    }
    uint32_t* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), tris.size()));
    std::copy(index.begin(), index.end(), ib);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene);
  res.build_ms = ms_since(t_build);
  std::vector<uint32_t>().swap(index);

  Classifier cl{d, rp, tris, grid_leaf_hash, opt, is_float, near_clip, far_clip};
  if (opt.keep_sample_categories) res.sample_flags.assign(d.samples.size(), 0);

  struct Local {
    std::array<uint64_t, kOracleCategoryCount> count{}, band{}, viol{};
    uint64_t illegal = 0, ties_overlap = 0, ties_unexplained = 0;
    double max_agree = 0;
    std::vector<OracleExample> examples;
  };
  tbb::enumerable_thread_specific<Local> locals;
  const int W = info.width, spp = res.spp;
  const size_t row_samples = size_t(W) * size_t(spp);
  const auto t_trace = Clock::now();

  tbb::parallel_for(
      tbb::blocked_range<int>(0, info.height), [&](const tbb::blocked_range<int>& rows) {
        Local& L = locals.local();
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        int32_t sxs[16], sys[16];
        for (int py = rows.begin(); py != rows.end(); ++py) {
          const size_t row0 = size_t(py) * row_samples;
          for (size_t c0 = 0; c0 < row_samples; c0 += 16) {
            const int n = int(std::min<size_t>(16, row_samples - c0));
            for (int k = 0; k < 16; ++k) {
              valid[k] = k < n ? -1 : 0;
              const size_t local = c0 + size_t(k < n ? k : 0);
              const int px = int(local / size_t(spp)), s = int(local % size_t(spp));
              const SampleRecord sr = make_sample(info.sampler, px, py, s);
              sxs[k] = sr.x;
              sys[k] = sr.y;
              oracle_detail::set_sample_ray(rh, k, sr, near_clip, far_clip);
              rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
              rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
              rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, scene, &ctx, &rh);
            for (int k = 0; k < n; ++k) {
              const size_t si = row0 + c0 + size_t(k);
              const SampleDumpRecord& smp = d.samples[si];
              const bool r_hit = smp.key != kEmptyKey;
              const bool e_hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
              const int64_t sx = sxs[k], sy = sys[k];
              OracleCategory cat = OracleCategory::kAgree;
              const float zr = r_hit ? key_depth(smp.key) : 0.0f;
              const float ze = e_hit ? rh.ray.tfar[k] : 0.0f;
              TriangleRef et{~0u, ~0u, 0};
              if (e_hit) et = tris[rh.hit.primID[k]];
              double rel = 0;
              if (r_hit && e_hit)
                rel = std::fabs(double(zr) - double(ze)) / std::max(double(zr), double(ze));
              if (r_hit && !e_hit)
                cat = OracleCategory::kOverCoverage;
              else if (!r_hit && e_hit)
                cat = OracleCategory::kHole;
              else if (r_hit && e_hit) {
                const bool same = smp.grid == et.grid && smp.mp == et.mp;
                if (same)
                  cat = rel <= opt.depth_tolerance ? OracleCategory::kAgree
                                                   : OracleCategory::kDepthMismatch;
                else
                  cat = rel <= opt.depth_tolerance ? OracleCategory::kDepthTie
                                                   : OracleCategory::kWrongWinner;
                if (cat == OracleCategory::kAgree) L.max_agree = std::max(L.max_agree, rel);
              }
              // Every rasterizer winner must own its sample under the exact fill rule, with
              // the key the sample holds.
              bool illegal = false, owns = false;
              if (r_hit) {
                if (smp.grid < d.grids.size() &&
                    smp.mp < uint32_t(d.grids[smp.grid].nu) * d.grids[smp.grid].nv) {
                  owns = cl.mp_owns(smp.grid, smp.mp, sx, sy);
                  illegal = !owns || !cl.mp_has_key(smp.grid, smp.mp, sx, sy, smp.key);
                } else {
                  illegal = true;
                }
              }
              if (illegal) {
                ++L.illegal;
                if (cat == OracleCategory::kAgree || cat == OracleCategory::kDepthTie)
                  cat = owns ? OracleCategory::kWrongWinner : OracleCategory::kOverCoverage;
              }
              bool in_band = false, violation = illegal, unexplained_tie = false;
              double dist = 1e300;
              if (cat != OracleCategory::kAgree) {
                const bool r_ok = r_hit && smp.grid < d.grids.size() &&
                                  smp.mp < uint32_t(d.grids[smp.grid].nu) * d.grids[smp.grid].nv;
                if (r_ok) cl.band_of_mp(smp.grid, smp.mp, sx, sy, dist, in_band);
                if (e_hit) cl.band_of_tri(et.grid, et.mp, et.tri, sx, sy, dist, in_band);
                if (in_band && e_hit && !violation &&
                    (cat == OracleCategory::kHole || cat == OracleCategory::kWrongWinner ||
                     cat == OracleCategory::kDepthTie)) {
                  // Does the triangle Embree hit own the sample exactly, with a smaller key?
                  uint64_t k2;
                  if (cl.exact_key(et.grid, et.mp, et.tri, sx, sy, k2) && k2 < smp.key)
                    violation = true;
                }
                if (cat == OracleCategory::kDepthTie && !in_band && !violation) {
                  // Away from every edge a tie needs a reason: Embree's triangle owns the sample
                  // too (coincident, intersecting or folded surfaces) and the rasterizer kept
                  // the smaller key of the two. Else it hides an error.
                  uint64_t k2;
                  const bool both_own = cl.exact_key(et.grid, et.mp, et.tri, sx, sy, k2);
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
              if (violation && (in_band || cat == OracleCategory::kDepthTie)) L.viol[size_t(cat)]++;
              // An illegal winner outside the band is already gated as a mismatch.
              if (opt.keep_sample_categories)
                res.sample_flags[si] =
                    uint8_t(uint8_t(cat) | (in_band ? kOracleEdgeBand : 0) |
                            (violation || unexplained_tie ? kOracleRuleViolation : 0) |
                            (r_hit ? kCoveredFlag : 0));
              if (cat != OracleCategory::kAgree) {
                size_t have = 0;
                for (const OracleExample& ex : L.examples) have += ex.category == cat;
                if (have < opt.max_examples) {
                  OracleExample ex{};
                  ex.sample = si;
                  ex.px = int((c0 + size_t(k)) / size_t(spp));
                  ex.py = py;
                  ex.s = int((c0 + size_t(k)) % size_t(spp));
                  ex.category = cat;
                  ex.edge_band = in_band;
                  ex.rule_violation = violation;
                  ex.raster_grid = r_hit ? smp.grid : ~0u;
                  ex.raster_mp = r_hit ? smp.mp : ~0u;
                  ex.embree_grid = et.grid;
                  ex.embree_mp = et.mp;
                  ex.embree_tri = e_hit ? et.tri : ~0u;
                  ex.raster_depth = zr;
                  ex.embree_depth = ze;
                  ex.edge_distance_units = dist;
                  L.examples.push_back(ex);
                }
              }
            }
          }
        }
      });
  res.trace_ms = ms_since(t_trace);
  for (const Local& L : locals) {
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
  // Keep max_examples per category after merging thread-local lists.
  std::vector<OracleExample> kept;
  for (const OracleExample& ex : res.examples) {
    size_t have = 0;
    for (const OracleExample& k : kept) have += k.category == ex.category;
    if (have < opt.max_examples) kept.push_back(ex);
  }
  res.examples.swap(kept);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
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
