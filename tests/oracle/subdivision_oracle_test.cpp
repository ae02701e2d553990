// SubdivisionMesh through the whole CPU pipeline against two evaluations of the limit surface
// that are not the renderer's: every diced vertex (and its normal) against OpenSubdiv's Bfr on
// the base mesh at the same (face, u, v), and every sample's coverage and depth against a ray
// cast of Embree's own Catmull-Clark surface (RTC_GEOMETRY_TYPE_SUBDIVISION) of the same mesh.
// The scenes are written as RIB from the test meshes, so the reader's tag handling is under test
// too (a dropped hole or crease shows as a vertex off the reference's surface).
#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"
#include "sample_coverage.h"
#include "subdivision_reference.h"

namespace reyes {
namespace {

using rib::SubdivisionMeshInput;
using subdiv_test::TestMesh;
using V = Vec3<double>;

double dot3(V a, V b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
double len3(V a) {
  return std::sqrt(dot3(a, a));
}

// Object -> camera: a rotation (row vectors, as RIB writes it), then 5 units away. Rigid, so
// distances and angles are the same in both spaces.
const double kC = 0.8, kS = 0.6;  // 36.87 degrees about x, then about y
const double kR[3][3] = {{kC, kS* kS, -kS* kC}, {0, kC, kS}, {kS, -kS* kC, kC* kC}};
const double kDepth = 5;

V to_camera(V p) {
  return {p.x * kR[0][0] + p.y * kR[1][0] + p.z * kR[2][0],
          p.x * kR[0][1] + p.y * kR[1][1] + p.z * kR[2][1],
          p.x * kR[0][2] + p.y * kR[1][2] + p.z * kR[2][2] + kDepth};
}
V vector_to_object(V v) {  // the inverse (transpose) of the rotation
  return {v.x * kR[0][0] + v.y * kR[0][1] + v.z * kR[0][2],
          v.x * kR[1][0] + v.y * kR[1][1] + v.z * kR[1][2],
          v.x * kR[2][0] + v.y * kR[2][1] + v.z * kR[2][2]};
}

std::string scene_text(const TestMesh& tm) {
  std::ostringstream s;
  s.precision(17);
  s << "Format 160 160 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [40]\n"
    << "WorldBegin\nLightSource \"ambientlight\" 1 \"intensity\" [1]\nSurface \"matte\"\n"
    << "ConcatTransform [";
  for (const auto& row : kR) s << row[0] << " " << row[1] << " " << row[2] << " 0 ";
  s << "0 0 " << kDepth << " 1]\n" << subdiv_test::to_rib(tm.mesh) << "WorldEnd\n";
  return s.str();
}

FrameOutput render(const TestMesh& tm, Scene* scene) {
  *scene = parse_rib_string(scene_text(tm), tm.name + ".rib");
  RenderSettings settings;
  settings.keep_stage_data = true;
  settings.threads = 1;
  return render_cpu(*scene, settings);
}

class SubdivisionOracle : public ::testing::TestWithParam<TestMesh> {};

// Position: within the converter's measured fit error (twice it: it is sampled) plus 32 float
// ULPs of the camera-space coordinates. Normal: exact patches to the float rounding of their
// derivatives, 32 ULPs of the coordinates over each derivative's length (a patch 0.05 across, 5
// units away, gets 3e-4 rad), plus the quadrics' 2e-4 rad; fitted ones are measured and
// reported; vertices where the limit's derivatives vanish (extraordinary vertices) have no
// parametric normal to compare.
TEST_P(SubdivisionOracle, DicedVerticesLieOnTheLimitSurface) {
  const TestMesh& tm = GetParam();
  const rib::SubdivisionResult conv = rib::subdivision_patches(tm.mesh);
  Scene scene;
  const FrameOutput f = render(tm, &scene);
  ASSERT_EQ(scene.primitives.size(), conv.patches.size()) << tm.name;
  const subdiv_test::LimitReference limit(tm.mesh);
  const StageData& d = f.stages;
  ASSERT_FALSE(d.grids.empty());
  double worst = 0, worst_exact_angle = 0, worst_fitted_angle = 0;
  size_t vertices = 0;
  for (const GridHeader& g : d.grids) {
    const rib::SubdivisionPatch& sp = conv.patches[g.prim_id];
    const size_t n = size_t(g.nu + 1) * (g.nv + 1);
    for (size_t k = 0; k < n; ++k) {
      const size_t v = g.vertex_offset + k;
      const V Pc{d.P[3 * v], d.P[3 * v + 1], d.P[3 * v + 2]};
      V L, LN;
      ASSERT_TRUE(limit.limit(sp.place, d.u[v], d.v[v], L, &LN))
          << tm.name << ": a grid on base face " << sp.place.base_face << ", which has no surface";
      const double coord = std::max({std::fabs(Pc.x), std::fabs(Pc.y), std::fabs(Pc.z)});
      const double tol = (sp.exact ? 0 : 2 * conv.fit_error) + 32 * std::ldexp(coord, -24);
      const double e = len3(Pc - to_camera(L));
      EXPECT_LE(e, tol) << tm.name << " base face " << sp.place.base_face << " (" << d.u[v] << ", "
                        << d.v[v] << ")";
      worst = std::max(worst, e / tol);
      ++vertices;
      if (len3(LN) < 1e-6) continue;
      const V N = vector_to_object({d.N[3 * v], d.N[3 * v + 1], d.N[3 * v + 2]});
      const double c = std::fabs(dot3(N, LN)) / (len3(N) * len3(LN));
      const double angle = std::acos(std::min(1.0, c));
      (sp.exact ? worst_exact_angle : worst_fitted_angle) =
          std::max(sp.exact ? worst_exact_angle : worst_fitted_angle, angle);
      if (!sp.exact) continue;
      const double ulps = 32 * std::ldexp(coord, -24);
      double ds = 0, dt = 0;
      limit.derivative_lengths(sp.place, d.u[v], d.v[v], ds, dt);
      EXPECT_LE(angle, 2e-4 + ulps / ds + ulps / dt)
          << tm.name << " normal, base face " << sp.place.base_face;
    }
  }
  RecordProperty("vertices", int(vertices));
  RecordProperty("worst_distance_over_tolerance", std::to_string(worst));
  RecordProperty("worst_normal_angle_exact", std::to_string(worst_exact_angle));
  RecordProperty("worst_normal_angle_fitted", std::to_string(worst_fitted_angle));
}

// Embree's subdivision surface of the mesh, in object space.
struct EmbreeSurface {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;

  explicit EmbreeSurface(const SubdivisionMeshInput& m) {
    device = rtcNewDevice(nullptr);
    scene = rtcNewScene(device);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SUBDIVISION);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.points.size()));
    for (size_t i = 0; i < m.points.size(); ++i)
      vb[3 * i] = float(m.points[i].x), vb[3 * i + 1] = float(m.points[i].y),
             vb[3 * i + 2] = float(m.points[i].z);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(unsigned), m.face_vertices.size()));
    std::copy(m.face_vertices.begin(), m.face_vertices.end(), ib);
    auto* fb = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_FACE, 0, RTC_FORMAT_UINT, sizeof(unsigned), m.face_sizes.size()));
    std::copy(m.face_sizes.begin(), m.face_sizes.end(), fb);
    // OpenSubdiv's sharpness 10 is infinitely sharp; Embree's is infinity.
    const auto weight = [](float s) {
      return s >= 10 ? std::numeric_limits<float>::infinity() : s;
    };
    if (!m.crease_sharpness.empty()) {
      auto* ci = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_EDGE_CREASE_INDEX, 0, RTC_FORMAT_UINT2,
                                  2 * sizeof(unsigned), m.crease_sharpness.size()));
      auto* cw = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_EDGE_CREASE_WEIGHT,
                                                             0, RTC_FORMAT_FLOAT, sizeof(float),
                                                             m.crease_sharpness.size()));
      for (size_t i = 0; i < m.crease_sharpness.size(); ++i)
        ci[2 * i] = unsigned(m.crease_edges[2 * i]),
               ci[2 * i + 1] = unsigned(m.crease_edges[2 * i + 1]),
               cw[i] = weight(m.crease_sharpness[i]);
    }
    if (!m.corners.empty()) {
      auto* vi = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX_CREASE_INDEX, 0, RTC_FORMAT_UINT,
                                  sizeof(unsigned), m.corners.size()));
      auto* vw = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX_CREASE_WEIGHT, 0, RTC_FORMAT_FLOAT,
                                  sizeof(float), m.corners.size()));
      for (size_t i = 0; i < m.corners.size(); ++i)
        vi[i] = unsigned(m.corners[i]), vw[i] = weight(m.corner_sharpness[i]);
    }
    if (!m.holes.empty()) {
      auto* hb = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_HOLE, 0, RTC_FORMAT_UINT, sizeof(unsigned), m.holes.size()));
      std::copy(m.holes.begin(), m.holes.end(), hb);
    }
    using B = rib::BoundaryInterpolation;
    rtcSetGeometrySubdivisionMode(g, 0,
                                  m.boundary == B::kNone ? RTC_SUBDIVISION_MODE_NO_BOUNDARY
                                  : m.boundary == B::kEdgeOnly
                                      ? RTC_SUBDIVISION_MODE_SMOOTH_BOUNDARY
                                      : RTC_SUBDIVISION_MODE_PIN_CORNERS);
    rtcSetGeometryTessellationRate(g, 64);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  ~EmbreeSurface() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }

  // The camera-space depth of the first hit of the camera ray through raster (rx, ry), or -1.
  double depth(const Camera& cam, double rx, double ry, double* cosine = nullptr) const {
    const double sx = cam.screen_left + rx * (cam.screen_right - cam.screen_left) / cam.xres;
    const double sy = cam.screen_top - ry * (cam.screen_top - cam.screen_bottom) / cam.yres;
    const V dir_c{sx / cam.inv_tan_half_fov, sy / cam.inv_tan_half_fov, 1};
    const V o = vector_to_object(V{0, 0, -kDepth}), dir = vector_to_object(dir_c);
    RTCRayHit rh{};
    rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
    rh.ray.dir_x = float(dir.x), rh.ray.dir_y = float(dir.y), rh.ray.dir_z = float(dir.z);
    rh.ray.tnear = 0, rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
    if (cosine) {
      const V n{rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
      *cosine = std::fabs(dot3(n, dir)) / (len3(n) * len3(dir));
    }
    return rh.ray.tfar;  // dir_c has z = 1: t is the camera-space depth
  }
};

// Coverage and depth per sample against Embree's ray cast (sample_coverage.h: 1e-3 of the depth
// over the incidence cosine covers a flat micropolygon's and Embree's tessellation's sag).
// Two of OpenSubdiv's rules are not Embree's, so those meshes are left to the Bfr test: Chaikin
// creases (Embree's creases follow the normal rule) and holes (OpenSubdiv keeps the limit surface
// of the faces around a hole as if it were there; Embree's differs next to it: on sheet_hole 382
// samples of 102,400 disagree in coverage next to the hole and depths by up to 0.55%, and with
// the hole tag dropped on both sides they agree).
TEST_P(SubdivisionOracle, CoverageAndDepthMatchEmbreesSubdivisionSurface) {
  const TestMesh& tm = GetParam();
  if (tm.mesh.chaikin) GTEST_SKIP() << "Embree has no Chaikin crease rule";
  if (!tm.mesh.holes.empty()) GTEST_SKIP() << "Embree's surface next to a hole is not OpenSubdiv's";
  Scene scene;
  const FrameOutput f = render(tm, &scene);
  const StageData& d = f.stages;
  const Camera& cam = scene.options.camera;
  const EmbreeSurface embree(tm.mesh);
  const oracle_test::CoverageComparison r = oracle_test::compare_coverage(
      d, [&](double rx, double ry) { return embree.depth(cam, rx, ry); },
      [&](double rx, double ry, double) {
        double cosine = 1;
        embree.depth(cam, rx, ry, &cosine);
        return cosine;
      });
  EXPECT_GT(r.covered, r.samples / 50) << tm.name << " is too small to test";
  EXPECT_EQ(r.interior_mismatch, 0u) << tm.name;
  EXPECT_EQ(r.depth_mismatch, 0u) << tm.name << " worst relative depth error " << r.worst_depth;
  RecordProperty("worst_relative_depth_error", std::to_string(r.worst_depth));
}

INSTANTIATE_TEST_SUITE_P(Meshes, SubdivisionOracle, ::testing::ValuesIn(subdiv_test::test_meshes()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace reyes
