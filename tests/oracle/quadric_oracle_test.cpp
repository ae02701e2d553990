// The seven quadrics against their own definitions (RISpec 3.2), not against the renderer's
// patches: every diced vertex satisfies the quadric's implicit equation and lies in its theta
// and z (or phi) range, every normal is parallel to the implicit gradient and faces outwards,
// and every sample's coverage and depth match a closed-form ray-quadric intersection. Each
// quadric has a partial sweep and, where it has one, a partial z or phi range, under a
// non-uniform, sheared transform.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "reyes/core/records.h"
#include "reyes/core/sampler.h"
#include "reyes/cpu/cpu_renderer.h"
#include "reyes/scene/rib_parser.h"
#include "sample_coverage.h"

namespace reyes {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct V3 {
  double x, y, z;
};
V3 operator-(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V3 operator*(V3 a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
double len(V3 a) {
  return std::sqrt(dot(a, a));
}

// The object-to-camera transform, as RIB writes it (row vectors: p' = p M, translation in the
// last row): shears and scales unequally, then moves 5 units away.
const double kM[4][4] = {
    {1.15, 0.20, -0.10, 0}, {-0.15, 0.80, 0.25, 0}, {0.10, -0.30, 1.05, 0}, {0.05, -0.10, 5.0, 1}};

// The inverse of the linear part, by cofactors.
struct Inverse {
  double a[3][3];
  Inverse() {
    const double(*m)[4] = kM;
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
        a[i][j] = (m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1]) / det;
      }
  }
};
const Inverse kInv;
// Camera-space vector (row) times the inverse linear part: object space.
V3 to_object_vector(V3 v) {
  return {v.x * kInv.a[0][0] + v.y * kInv.a[1][0] + v.z * kInv.a[2][0],
          v.x * kInv.a[0][1] + v.y * kInv.a[1][1] + v.z * kInv.a[2][1],
          v.x * kInv.a[0][2] + v.y * kInv.a[1][2] + v.z * kInv.a[2][2]};
}
V3 to_object(V3 p) {
  return to_object_vector(p - V3{kM[3][0], kM[3][1], kM[3][2]});
}
// A normal transforms by the transpose of the linear part (object = M_lin n, row convention).
V3 normal_to_object(V3 n) {
  return {kM[0][0] * n.x + kM[0][1] * n.y + kM[0][2] * n.z,
          kM[1][0] * n.x + kM[1][1] * n.y + kM[1][2] * n.z,
          kM[2][0] * n.x + kM[2][1] * n.y + kM[2][2] * n.z};
}

// One quadric: its request, its implicit function F (0 on the surface, > 0 outside), F's
// gradient, its z range and its sweep.
struct QuadricCase {
  const char* name;
  const char* request;
  double thetamax;  // degrees
  double zlo, zhi;  // object-space z range of the surface
  double (*F)(V3);
  V3 (*gradient)(V3);
  double size;  // its largest radius, for tolerances
};

// Hyperboloid 0.4 -0.7 -0.6  0.9 0.3 0.6: the line p(v) = p1 + v (p2 - p1) turned about z; at
// height z its radius^2 is |p_xy(v)|^2 with v = (z + 0.6) / 1.2.
const V3 kH1{0.4, -0.7, -0.6}, kH2{0.9, 0.3, 0.6};
double hyper_r2(double z, double* d_dz) {
  const double v = (z - kH1.z) / (kH2.z - kH1.z);
  const V3 p = kH1 + (kH2 - kH1) * v, d = kH2 - kH1;
  if (d_dz) *d_dz = 2 * (p.x * d.x + p.y * d.y) / (kH2.z - kH1.z);
  return p.x * p.x + p.y * p.y;
}

const QuadricCase kCases[] = {
    {"sphere", "Sphere 1 -0.6 0.8 290", 290, -0.6, 0.8, [](V3 p) { return dot(p, p) - 1; },
     [](V3 p) { return p * 2; }, 1},
    {"cylinder", "Cylinder 0.8 -0.7 0.5 250", 250, -0.7, 0.5,
     [](V3 p) { return p.x * p.x + p.y * p.y - 0.64; },
     [](V3 p) {
       return V3{2 * p.x, 2 * p.y, 0};
     },
     0.8},
    {"cone", "Cone 1.3 0.9 300", 300, 0, 1.3,
     [](V3 p) {
       const double r = 0.9 * (1 - p.z / 1.3);
       return p.x * p.x + p.y * p.y - r * r;
     },
     [](V3 p) {
       const double k = 0.9 / 1.3;
       return V3{2 * p.x, 2 * p.y, 2 * k * k * (1.3 - p.z)};
     },
     0.9},
    {"disk", "Disk 0.4 0.9 270", 270, 0.4, 0.4, [](V3 p) { return p.z - 0.4; },
     [](V3) {
       return V3{0, 0, 1};
     },
     0.9},
    {"paraboloid", "Paraboloid 0.9 0.2 1.3 310", 310, 0.2, 1.3,
     [](V3 p) { return p.x * p.x + p.y * p.y - 0.81 / 1.3 * p.z; },
     [](V3 p) {
       return V3{2 * p.x, 2 * p.y, -0.81 / 1.3};
     },
     0.9},
    {"hyperboloid", "Hyperboloid 0.4 -0.7 -0.6  0.9 0.3 0.6 280", 280, -0.6, 0.6,
     [](V3 p) { return p.x * p.x + p.y * p.y - hyper_r2(p.z, nullptr); },
     [](V3 p) {
       double d;
       hyper_r2(p.z, &d);
       return V3{2 * p.x, 2 * p.y, -d};
     },
     1.0},
    {"torus", "Torus 0.8 0.3 -60 200 320", 320, -0.3, 0.3,
     [](V3 p) {
       const double q = std::hypot(p.x, p.y) - 0.8;
       return q * q + p.z * p.z - 0.09;
     },
     [](V3 p) {
       const double rho = std::hypot(p.x, p.y), q = rho - 0.8;
       return V3{2 * q * p.x / rho, 2 * q * p.y / rho, 2 * p.z};
     },
     1.1},
};

void PrintTo(const QuadricCase& c, std::ostream* os) {
  *os << c.name;
}

std::string scene_text(const QuadricCase& c) {
  std::ostringstream s;
  s.precision(17);
  s << "Format 160 160 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" [40]\n"
    << "WorldBegin\nLightSource \"ambientlight\" 1 \"intensity\" [1]\nSurface \"matte\"\n"
    << "ConcatTransform [";
  for (const auto& row : kM)
    for (double x : row) s << x << " ";
  s << "]\n" << c.request << "\nWorldEnd\n";
  return s.str();
}

FrameOutput render(const QuadricCase& c, Scene* scene = nullptr) {
  const Scene s = parse_rib_string(scene_text(c), std::string(c.name) + ".rib");
  RenderSettings settings;
  settings.keep_stage_data = true;
  settings.threads = 1;
  if (scene) *scene = s;
  return render_cpu(s, settings);
}

// The angle of an object-space point about z, in [0, 360) degrees.
double theta_of(V3 p) {
  double t = std::atan2(p.y, p.x) * 180 / kPi;
  return t < 0 ? t + 360 : t;
}

// How far the quadric was turned to reach p: its angle about z, less (for the hyperboloid,
// whose line does not start at theta 0) the angle of the line's point at p's height.
double sweep_of(const QuadricCase& c, V3 p) {
  double th = theta_of(p);
  if (std::string(c.name) == "hyperboloid") {
    const double v = (p.z - kH1.z) / (kH2.z - kH1.z);
    th -= theta_of(kH1 + (kH2 - kH1) * v);
    th = th < 0 ? th + 360 : th;
  }
  return th;
}

// Whether a sweep angle lies in [0, thetamax], `slack` degrees either side.
bool in_sweep(double th, double thetamax, double slack) {
  return th <= thetamax + slack || th >= 360 - slack;
}

class Quadric : public ::testing::TestWithParam<QuadricCase> {};

// Tolerances. Position: the cubic arcs' radial error (at most 1.82e-5 alpha^6 of the radius for
// arcs of alpha = 45 degrees, reyes/scene/rib/quadric_patches.h, for the turn and the profile)
// plus 32 float ULPs of the camera-space coordinates, carried back to object space by the
// inverse's row norms. Normal: the approximation's slope error (a few 1e-5 rad) and the pole
// nudge (a vertex on a collapsed edge takes its normal 1/512 of the patch inwards).
TEST_P(Quadric, DicedVerticesLieOnTheSurfaceWithNormalsAlongTheGradient) {
  const QuadricCase& c = GetParam();
  const FrameOutput f = render(c);
  const StageData& d = f.stages;
  ASSERT_FALSE(d.grids.empty());
  const double arc = 1.82e-5 * std::pow(kPi / 4, 6) * 2 * c.size;
  double inv_norm = 0;
  for (const auto& row : kInv.a)
    inv_norm = std::max(inv_norm, std::fabs(row[0]) + std::fabs(row[1]) + std::fabs(row[2]));
  double worst_distance = 0, worst_angle = 0;
  size_t vertices = 0;
  for (const GridHeader& g : d.grids) {
    const size_t n = size_t(g.nu + 1) * (g.nv + 1);
    for (size_t k = 0; k < n; ++k) {
      const size_t v = g.vertex_offset + k;
      const V3 Pc{d.P[3 * v], d.P[3 * v + 1], d.P[3 * v + 2]};
      const V3 Nc{d.N[3 * v], d.N[3 * v + 1], d.N[3 * v + 2]};
      const V3 P = to_object(Pc);
      const V3 grad = c.gradient(P);
      // |F| / |grad F| is the distance to the surface to first order.
      const double distance = std::fabs(c.F(P)) / len(grad);
      const double coord = std::max({std::fabs(Pc.x), std::fabs(Pc.y), std::fabs(Pc.z)});
      const double tol = arc + 32 * std::ldexp(coord, -24) * inv_norm * std::sqrt(3.0);
      EXPECT_LE(distance, tol) << c.name << " vertex " << k << " of grid " << g.prim_id;
      worst_distance = std::max(worst_distance, distance / tol);
      // In range: theta within the sweep, z within the band.
      // The position tolerance, as an angle at this vertex's distance from the axis.
      const double rho = std::hypot(P.x, P.y);
      const double slack = rho > 0 ? std::min(180.0, tol / rho * 180 / kPi) : 180.0;
      const double th = sweep_of(c, P);
      EXPECT_TRUE(in_sweep(th, c.thetamax, slack))
          << c.name << ": theta " << th << " beyond thetamax " << c.thetamax;
      EXPECT_GE(P.z, c.zlo - 1e-5) << c.name;
      EXPECT_LE(P.z, c.zhi + 1e-5) << c.name;
      // The renderer's N (dPdu x dPdv, oriented) against the gradient, both in object space.
      const V3 N = normal_to_object(Nc);
      const double cosine = dot(N, grad) / (len(N) * len(grad));
      const double angle = std::acos(std::min(1.0, std::fabs(cosine)));
      // The cone's apex is a singular point (no tangent plane): its normal is not checked.
      const bool at_pole = rho < 1e-3 * c.size;
      if (at_pole && std::string(c.name) == "cone") continue;
      EXPECT_LE(angle, at_pole ? 1e-2 : 2e-4) << c.name << " normal at vertex " << k;
      EXPECT_GT(cosine, 0) << c.name << ": the normal faces inwards at vertex " << k;
      worst_angle = std::max(worst_angle, at_pole ? 0.0 : angle);
      ++vertices;
    }
  }
  RecordProperty("vertices", int(vertices));
  RecordProperty("worst_distance_over_tolerance", std::to_string(worst_distance));
  RecordProperty("worst_normal_angle", std::to_string(worst_angle));
}

// The nearest hit of the camera ray through raster point (rx, ry) with the quadric, inside its
// sweep and band: the camera-space depth, or -1 when it misses. Closed form per kind, in
// object space (the ray transformed there), all roots of the quadratic tried.
double ray_depth(const QuadricCase& c, const Camera& cam, double rx, double ry);
// |cos| of the angle between that ray and the surface normal at its hit at `depth`.
double incidence_cosine(const QuadricCase& c, const Camera& cam, double rx, double ry,
                        double depth);

TEST_P(Quadric, CoverageAndDepthMatchARayQuadricIntersectionPerSample) {
  const QuadricCase& c = GetParam();
  Scene scene;
  const FrameOutput f = render(c, &scene);
  const StageData& d = f.stages;
  const Camera& cam = scene.options.camera;
  const oracle_test::CoverageComparison r = oracle_test::compare_coverage(
      d, [&](double rx, double ry) { return ray_depth(c, cam, rx, ry); },
      [&](double rx, double ry, double depth) { return incidence_cosine(c, cam, rx, ry, depth); });
  EXPECT_GT(r.covered, r.samples / 50) << c.name << " is too small to test";
  EXPECT_EQ(r.interior_mismatch, 0u) << c.name;
  EXPECT_EQ(r.depth_mismatch, 0u) << c.name << " worst relative depth error " << r.worst_depth;
  RecordProperty("worst_relative_depth_error", std::to_string(r.worst_depth));
}

INSTANTIATE_TEST_SUITE_P(Kinds, Quadric, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// --- the closed-form ray intersection -------------------------------------------------------

bool in_range(const QuadricCase& c, V3 p) {
  if (!in_sweep(sweep_of(c, p), c.thetamax, 1e-12)) return false;
  if (std::string(c.name) == "disk") return std::hypot(p.x, p.y) <= 0.9;
  if (std::string(c.name) == "torus") {
    // phi in [-60, 200]: the angle of (rho - R, z) around the tube.
    double phi = std::atan2(p.z, std::hypot(p.x, p.y) - 0.8) * 180 / kPi;
    if (phi < -60) phi += 360;
    return phi >= -60 && phi <= 200;
  }
  return p.z >= c.zlo && p.z <= c.zhi;
}

// Roots of F(o + t d) = 0 for t > 0: quadratic for every kind but the torus (quartic), which
// is found by bracketing F along the ray on a fine grid and bisecting.
struct Ray {
  V3 o, d;  // object space; the camera-space depth of o + t d is t
  V3 dir;   // d in camera space
};
Ray object_ray(const Camera& cam, double rx, double ry) {
  const double sx = cam.screen_left + rx * (cam.screen_right - cam.screen_left) / cam.xres;
  const double sy = cam.screen_top - ry * (cam.screen_top - cam.screen_bottom) / cam.yres;
  const V3 dir_c{sx / cam.inv_tan_half_fov, sy / cam.inv_tan_half_fov, 1};
  return {to_object({0, 0, 0}), to_object_vector(dir_c), dir_c};
}

double incidence_cosine(const QuadricCase& c, const Camera& cam, double rx, double ry,
                        double depth) {
  const Ray ray = object_ray(cam, rx, ry);
  // Angles are not kept by the shear, so measure it in camera space: the normal there is the
  // object gradient through the inverse transpose.
  const V3 g = c.gradient(ray.o + ray.d * depth);
  const V3 n{g.x * kInv.a[0][0] + g.y * kInv.a[0][1] + g.z * kInv.a[0][2],
             g.x * kInv.a[1][0] + g.y * kInv.a[1][1] + g.z * kInv.a[1][2],
             g.x * kInv.a[2][0] + g.y * kInv.a[2][1] + g.z * kInv.a[2][2]};
  return std::fabs(dot(n, ray.dir)) / (len(n) * len(ray.dir));
}

double ray_depth(const QuadricCase& c, const Camera& cam, double rx, double ry) {
  const Ray ray = object_ray(cam, rx, ry);
  const V3 o = ray.o, d = ray.d;
  auto F = [&](double t) { return c.F(o + d * t); };
  double best = -1;
  auto consider = [&](double t) {
    if (t > 0 && in_range(c, o + d * t) && (best < 0 || t < best)) best = t;
  };
  if (std::string(c.name) == "torus") {
    // |o| is about 5 and the torus spans about 1.1 around the origin: t in [3, 7], in steps
    // of 0.005 (two roots closer than that are a grazing ray: an edge sample).
    const int n = 800;
    double t0 = 3, f0 = F(t0);
    for (int i = 1; i <= n; ++i) {
      const double t1 = 3 + 4.0 * i / n, f1 = F(t1);
      if ((f0 < 0) != (f1 < 0)) {
        double a = t0, b = t1, fa = f0;
        for (int k = 0; k < 40; ++k) {
          const double m = 0.5 * (a + b), fm = F(m);
          if ((fm < 0) == (fa < 0))
            a = m, fa = fm;
          else
            b = m;
        }
        consider(0.5 * (a + b));
      }
      t0 = t1, f0 = f1;
    }
    return best;
  }
  // F is quadratic in t: recover its coefficients from three values.
  const double f0 = F(0), f1 = F(1), fm = F(-1);
  const double A = 0.5 * (f1 + fm) - f0, B = 0.5 * (f1 - fm), C = f0;
  if (std::fabs(A) < 1e-14) {
    if (B != 0) consider(-C / B);
    return best;
  }
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return best;
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  consider(q / A);
  if (q != 0) consider(C / q);
  return best;
}

}  // namespace
}  // namespace reyes
