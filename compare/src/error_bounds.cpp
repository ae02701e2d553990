// Per-vertex bounds of the forward error model for one dump. See error_bounds.h and
// docs/verification.md section 7.
#include "reyes/compare/error_bounds.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "reyes/core/bezier.h"
#include "reyes/core/displacement.h"
#include "reyes/core/float_error.h"
#include "reyes/core/grid.h"
#include "reyes/core/shading_error.h"
#include "reyes/frame/frame_setup.h"

namespace reyes {

namespace fe = float_error;

std::string ill_conditioned_names(uint8_t flags) {
  std::string s;
  auto add = [&](uint8_t bit, const char* name) {
    if (!(flags & bit)) return;
    if (!s.empty()) s += "+";
    s += name;
  };
  add(kCollapsedEdge, "collapsed edge");
  add(kPoorConditioning, "poor conditioning");
  add(kGrazing, "grazing");
  add(kDisplacedFallback, "displaced-normal fallback");
  return s.empty() ? "well-conditioned" : s;
}

namespace {

// What the bounds need of one primitive: its double camera-space keys and, per coordinate, the
// largest control-point magnitude over every key.
struct PrimitiveOperands {
  std::vector<BezierPatch<double>> keys;
  double magnitude[3] = {0, 0, 0};
  double max_magnitude = 0;
};

PrimitiveOperands primitive_operands(const Scene& scene, const FrameMotion& motion, size_t prim) {
  PrimitiveOperands o;
  o.keys = primitive_keys(scene, motion, prim);
  for (const BezierPatch<double>& k : o.keys)
    for (const Vec3d& p : k.p)
      for (int c = 0; c < 3; ++c) o.magnitude[c] = std::max(o.magnitude[c], std::fabs(p[c]));
  o.max_magnitude = std::max({o.magnitude[0], o.magnitude[1], o.magnitude[2]});
  return o;
}

// The largest texel and the largest step between neighbouring texels of the 4 x 4 texels
// around a height-map lookup at (s, t): what the bilinear value can move by when the texel
// coordinate moves by less than a texel.
void local_map_range(const Scene& scene, const Displacement& d, double s, double t,
                     double& max_texel, double& max_step) {
  max_texel = max_step = 0;
  const float* texels = scene.texels.data() + d.map_offset;
  const int x0 = int(std::floor(s * d.map_width - 0.5)),
            y0 = int(std::floor(t * d.map_height - 0.5));
  auto at = [&](int x, int y) {
    x = std::clamp(x, 0, d.map_width - 1);
    y = std::clamp(y, 0, d.map_height - 1);
    return double(texels[size_t(y) * size_t(d.map_width) + size_t(x)]);
  };
  for (int y = y0 - 1; y <= y0 + 2; ++y)
    for (int x = x0 - 1; x <= x0 + 2; ++x) {
      const double v = at(x, y);
      max_texel = std::max(max_texel, std::fabs(v));
      if (x < x0 + 2) max_step = std::max(max_step, std::fabs(at(x + 1, y) - v));
      if (y < y0 + 2) max_step = std::max(max_step, std::fabs(at(x, y + 1) - v));
    }
}

double norm3(const double e[3]) {
  return std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

// The analytic normal's bound at one key: the leaf's derivatives (the primitive's scaled by the
// leaf's extent), their error bounds, and the fallback test of patch_normal.
struct NormalBound {
  double angle = 0;
  uint8_t ill = kWellConditioned;
  Vec3d dPds, dPdt;
};

// Second derivatives of a bicubic patch at (u, v): d2P/du2, d2P/dudv, d2P/dv2.
void second_derivatives(const BezierPatch<double>& p, double u, double v, Vec3d& uu, Vec3d& uv,
                        Vec3d& vv) {
  auto second = [](double t, double w[4]) {
    w[0] = 6 * (1 - t), w[1] = 18 * t - 12, w[2] = 6 - 18 * t, w[3] = 6 * t;
  };
  double wu[4], wv[4], du[4], dv[4], su[4], sv[4];
  bernstein3(u, wu);
  bernstein3(v, wv);
  bernstein3_derivative(u, du);
  bernstein3_derivative(v, dv);
  second(u, su);
  second(v, sv);
  uu = uv = vv = Vec3d();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const Vec3d& b = p.at(r, c);
      uu += b * (su[c] * wv[r]);
      uv += b * (du[c] * dv[r]);
      vv += b * (wu[c] * sv[r]);
    }
}

NormalBound analytic_normal_bound(const BezierPatch<double>& key, const PrimitiveOperands& o,
                                  const LeafRecord& leaf, double u_param, double v_param, double u,
                                  double threshold) {
  NormalBound nb;
  const PatchSample<double> s = evaluate_patch(key, u_param, v_param);
  const double eu = double(leaf.u1 - leaf.u0), ev = double(leaf.v1 - leaf.v0);
  nb.dPds = s.dPdu * eu;
  nb.dPdt = s.dPdv * ev;
  Vec3d uu, uv, vv;
  second_derivatives(key, u_param, v_param, uu, uv, vv);
  const Vec3d n_vec = cross(nb.dPds, nb.dPdt);
  const double n = length(n_vec);
  const Vec3d unit = n > 0 ? n_vec * (1.0 / n) : Vec3d(1, 1, 1) * 0.5773502691896258;
  double es2 = 0, et2 = 0, es_n = 0, et_n = 0;
  for (int c = 0; c < 3; ++c) {
    const double ss = std::fabs(uu[c]) * eu * eu, st = std::fabs(uv[c]) * eu * ev,
                 tt = std::fabs(vv[c]) * ev * ev;
    const double es =
        fe::derivative_s_error(o.magnitude[c], leaf.depth, std::fabs(nb.dPds[c]), ss + st, u);
    const double et = fe::derivative_t_error(o.magnitude[c], leaf.depth, tt + st, u);
    es2 += es * es;
    et2 += et * et;
    es_n += es * std::fabs(unit[c]);
    et_n += et * std::fabs(unit[c]);
  }
  const double a = length(nb.dPds), b = length(nb.dPdt);
  const double da = std::sqrt(es2), db = std::sqrt(et2);
  nb.angle = fe::cross_angle_error(a, b, da, db, es_n, et_n, n, u);
  // patch_normal falls back when a derivative is within its rounding noise (64 ULPs of the
  // leaf's largest coordinate, at most the primitive's) or the product is tiny against them.
  const double noise = 64 * 2 * u * o.max_magnitude;
  const double scale = a * a + b * b;
  if (std::min(a - da, b - db) <= 2 * noise || n <= 2e-6 * scale) nb.ill |= kCollapsedEdge;
  if (nb.angle > threshold) nb.ill |= kPoorConditioning;
  return nb;
}

// |moved - exact| of primitive `shader`'s displacement at primitive parameters (u, v).
double moved_error(const Displacement& sh, const Scene& scene, float u_param, float v_param,
                   double moved, double u) {
  const double ss = sh.s_range[0] + u_param * (sh.s_range[1] - sh.s_range[0]);
  const double tt = sh.t_range[0] + v_param * (sh.t_range[1] - sh.t_range[0]);
  double amount_error = 0;
  if (sh.type == DisplacementType::kBumps) {
    amount_error = fe::bump_amount_error(sh.amplitude, sh.frequency * ss, sh.frequency * tt, u);
  } else if (sh.type == DisplacementType::kHeightMap) {
    double texel, step;
    local_map_range(scene, sh, ss, tt, texel, step);
    amount_error =
        fe::height_map_amount_error(sh.Km, ss * sh.map_width, tt * sh.map_height, step, texel, u);
  }
  return amount_error * std::fabs(sh.to_camera) + fe::gamma(1, u) * std::fabs(moved);
}

struct FrameContext {
  const StageData& d;
  const Scene& scene;
  FrameMotion motion;
  std::vector<PrimitiveOperands> prims;
  std::vector<const Displacement*> displacement;  // per primitive; null: not displaced
  CameraT<double> cam;
  double u, threshold;
};

// Raster error (the larger of x and y) of a camera-space point with error e.
double raster_error_of(const CameraT<double>& cam, const Vec3d& P, const double e[3], double u) {
  double ex, ey;
  fe::raster_position_error(cam, P.x, P.y, P.z, e, u, ex, ey);
  return std::max(ex, ey);
}

template <typename T>
void raster_position(const CameraT<double>& cam, const Vec3d& P, double& x, double& y) {
  const Vec3<T> r = project_to_raster(cam.as<T>(), Vec3<T>(T(P.x), T(P.y), T(P.z)));
  x = double(r.x);
  y = double(r.y);
}

// What the displaced grid's normals need of each vertex: the part of its position bound along
// the axes and the part perpendicular to its analytic normal (unit, `n`).
struct DisplacedVertex {
  double along[3] = {0, 0, 0};
  double perpendicular = 0;
  Vec3d n;
  double analytic_angle = 0;
};

// Positions of one grid vertex at every key (VertexBound::P, DumpBounds::P_later), with its
// analytic normal's bound.
void vertex_positions(const FrameContext& f, const GridHeader& h, size_t k, DumpBounds& out,
                      DisplacedVertex& dv) {
  const StageData& d = f.d;
  const LeafRecord& leaf = d.leaves[h.leaf_index];
  const PrimitiveOperands& o = f.prims[h.prim_id];
  const Displacement* disp = f.displacement[h.prim_id];
  const size_t vi = h.vertex_offset + k, vertices = d.P.size() / 3;
  const double up = d.u[vi], vp = d.v[vi], u = f.u;
  VertexBound& vb = out.vertex[vi];
  // The displacement and its error depend on (u, v) alone: the same at every key.
  double m = 0, me = 0;
  if (disp) {
    const float amount =
        displacement_amount(DisplacementRef{disp, f.scene.texels.data()}, float(up), float(vp));
    m = double(amount) * double(disp->to_camera);
    me = moved_error(*disp, f.scene, float(up), float(vp), m, u);
  }
  for (int key = 0; key < d.info.motion_slots(); ++key) {
    const NormalBound nb =
        analytic_normal_bound(o.keys[size_t(key)], o, leaf, up, vp, u, f.threshold);
    double e[3];
    for (int c = 0; c < 3; ++c)
      e[c] = fe::position_error(o.magnitude[c], leaf.depth, std::fabs(nb.dPds[c]),
                                std::fabs(nb.dPdt[c]), u);
    if (disp) {
      const double* P = key == 0 ? &d.P[vi * 3] : &d.P_later[(size_t(key - 1) * vertices + vi) * 3];
      const Vec3d nc = cross(nb.dPds, nb.dPdt);
      const double len = length(nc);
      const Vec3d nu = len > 0 ? nc * (1.0 / len) : Vec3d(0, 0, 1);
      const double n[3] = {nu.x, nu.y, nu.z};
      const fe::DisplacedError de = fe::displaced_position_error(e, m, nb.angle, me, P, n, u);
      for (int c = 0; c < 3; ++c) e[c] = fe::displaced_component_error(de, n, c);
      if (key == 0) {
        for (int c = 0; c < 3; ++c) dv.along[c] = de.along[c];
        dv.perpendicular = de.perpendicular;
        dv.n = nu;
      }
    }
    if (key == 0) {
      for (int c = 0; c < 3; ++c) vb.P[c] = float(e[c]);
      vb.normal = float(nb.angle);
      vb.ill = nb.ill;
      dv.analytic_angle = nb.angle;
    } else {
      for (int c = 0; c < 3; ++c)
        out.P_later[(size_t(key - 1) * vertices + vi) * 3 + size_t(c)] = float(e[c]);
    }
  }
}

// displaced_grid_normal: the normal from differences of neighbouring displaced positions. Only
// the parts of the neighbours' errors along the normal tilt it: their axis parts projected,
// and their parts perpendicular to their own analytic normal by the sine of its angle to this.
void displaced_normal(const FrameContext& f, const GridHeader& h, int i, int j,
                      const std::vector<DisplacedVertex>& dv, DumpBounds& out) {
  const StageData& d = f.d;
  const double u = f.u;
  const int row = h.nu + 1;
  auto index = [&](int x, int y) { return size_t(y * row + x); };
  auto P = [&](int x, int y) {
    const size_t vi = h.vertex_offset + index(x, y);
    return Vec3d(d.P[vi * 3], d.P[vi * 3 + 1], d.P[vi * 3 + 2]);
  };
  const int i0 = i > 0 ? i - 1 : i, i1 = i < h.nu ? i + 1 : i;
  const int j0 = j > 0 ? j - 1 : j, j1 = j < h.nv ? j + 1 : j;
  const Vec3d du = P(i1, j) - P(i0, j), dvv = P(i, j1) - P(i, j0);
  const Vec3d nd = cross(du, dvv);
  const double n = length(nd);
  const Vec3d unit = n > 0 ? nd * (1.0 / n) : Vec3d(1, 1, 1) * 0.5773502691896258;
  auto errors = [&](int xa, int ya, int xb, int yb, const Vec3d& diff, double& euclid,
                    double& along_n) {
    double e2 = 0;
    along_n = 0;
    for (int c = 0; c < 3; ++c) {
      const double ec = double(out.vertex[h.vertex_offset + index(xa, ya)].P[c]) +
                        double(out.vertex[h.vertex_offset + index(xb, yb)].P[c]) +
                        fe::gamma(1, u) * std::fabs(diff[c]);
      e2 += ec * ec;
    }
    euclid = std::sqrt(e2);
    for (const size_t q : {index(xa, ya), index(xb, yb)}) {
      const DisplacedVertex& x = dv[q];
      for (int c = 0; c < 3; ++c) along_n += x.along[c] * std::fabs(unit[c]);
      const double cosine = std::fabs(dot(x.n, unit));
      along_n += x.perpendicular * std::sqrt(std::max(0.0, 1 - cosine * cosine));
    }
    along_n += fe::gamma(1, u) * (std::fabs(diff.x * unit.x) + std::fabs(diff.y * unit.y) +
                                  std::fabs(diff.z * unit.z));
  };
  double eu, ev, eu_n, ev_n;
  errors(i1, j, i0, j, du, eu, eu_n);
  errors(i, j1, i, j0, dvv, ev, ev_n);
  const double a = length(du), b = length(dvv);
  const double moved_n = eu * b + a * ev + eu * ev;
  VertexBound& vb = out.vertex[h.vertex_offset + index(i, j)];
  const double scale = a * a * b * b;
  // The fallback (n^2 <= 1e-12 scale) may be taken on one side and not the other.
  const double lo = std::max(0.0, n - moved_n), hi = n + moved_n;
  const bool surely_kept = lo * lo > scale * 1e-12 * (1 + 1e-6) && lo > 0;
  const bool surely_fallback = !(hi * hi > scale * 1e-12);
  if (surely_fallback) {
    vb.normal = float(dv[index(i, j)].analytic_angle);
  } else if (!surely_kept) {
    vb.ill |= kDisplacedFallback;
    vb.normal = float(3.141592653589793);
  } else {
    const double angle = fe::cross_angle_error(a, b, eu, ev, eu_n, ev_n, n, u);
    vb.normal = float(angle);
    // The analytic normal's trouble does not reach a difference normal that is kept.
    vb.ill &= uint8_t(~(kCollapsedEdge | kPoorConditioning));
    if (angle > f.threshold) vb.ill |= kPoorConditioning;
  }
}

// The primitive variables at a vertex (apply_variables in double at the dump's parameters)
// and their bounds: the vertex's Cs into `material`, its N and st into `in`.
void apply_variable_bounds(const FrameContext& f, const GridHeader& h, size_t vi,
                           Material& material, fe::ShadingErrorInput& in) {
  const Primitive& prim = f.scene.primitives[h.prim_id];
  if (prim.variables < 0) return;
  const PrimitiveVariables<double>& pv = f.scene.variables[size_t(prim.variables)];
  const bool displaced = f.displacement[h.prim_id] != nullptr;
  ShadingPoint sp{};
  apply_variables(pv, f.d.u[vi], f.d.v[vi], displaced, material, in.N, sp);
  const double s = f.d.u[vi], t = f.d.v[vi];
  if (pv.mask & kVariableCs) in.Cs_error = fe::variable_error(pv.Cs, s, t, f.u);
  if ((pv.mask & kVariableN) && !displaced) {
    const double e = length(fe::variable_error(pv.N, s, t, f.u)), n = length(in.N);
    in.normal = n > e ? std::asin(std::fmin(1.0, e / (n - e))) : 3.141592653589793;
  }
  if (pv.mask & kVariableSt) {
    const Vec3d e = fe::variable_error(pv.st, s, t, f.u);
    in.st_variable = true;
    in.st_error[0] = e.x, in.st_error[1] = e.y;
  }
}

// Raster position and colour bounds of one vertex from its final position and normal bounds.
void vertex_raster_and_colour(const FrameContext& f, const GridHeader& h, size_t k,
                              DumpBounds& out) {
  const StageData& d = f.d;
  const size_t vi = h.vertex_offset + k;
  VertexBound& vb = out.vertex[vi];
  const Primitive& prim = f.scene.primitives[h.prim_id];
  const Vec3d P(d.P[vi * 3], d.P[vi * 3 + 1], d.P[vi * 3 + 2]);
  const double e[3] = {vb.P[0], vb.P[1], vb.P[2]};
  vb.raster = float(raster_error_of(f.cam, P, e, f.u));
  if (d.info.precision == "double")
    raster_position<double>(f.cam, P, out.raster_x[vi], out.raster_y[vi]);
  else
    raster_position<float>(f.cam, P, out.raster_x[vi], out.raster_y[vi]);
  fe::ShadingErrorInput in;
  Material material = f.scene.materials[size_t(prim.material)];
  in.material = &material;
  in.lights = f.scene.lights.data();
  in.light_count = int(f.scene.lights.size());
  in.P = P;
  in.N = Vec3d(d.N[vi * 3], d.N[vi * 3 + 1], d.N[vi * 3 + 2]);
  in.position = norm3(e);
  in.normal = vb.normal;
  for (int c = 0; c < 2; ++c) in.u_range[c] = prim.u_range[c], in.v_range[c] = prim.v_range[c];
  in.u = f.u;
  apply_variable_bounds(f, h, vi, material, in);
  const fe::ShadingError se = fe::shading_error(in);
  for (int c = 0; c < 3; ++c) vb.Ci[c] = float(se.bound[c]);
  if (se.grazing) vb.ill |= kGrazing;
}

// One grid: positions (every key), normals, raster positions, colours.
void grid_bounds(const FrameContext& f, const GridHeader& h, DumpBounds& out) {
  const size_t nverts = grid_vertex_count(h.nu, h.nv);
  std::vector<DisplacedVertex> dv(nverts);
  for (size_t k = 0; k < nverts; ++k) vertex_positions(f, h, k, out, dv[k]);
  if (f.displacement[h.prim_id])
    for (int j = 0; j <= h.nv; ++j)
      for (int i = 0; i <= h.nu; ++i) displaced_normal(f, h, i, j, dv, out);
  for (size_t k = 0; k < nverts; ++k) vertex_raster_and_colour(f, h, k, out);
}

}  // namespace

DumpBounds compute_bounds(const StageData& d, const Scene& scene, double normal_threshold) {
  FrameContext f{d,
                 scene,
                 frame_motion(scene),
                 {},
                 {},
                 d.info.camera,
                 d.info.precision == "double" ? fe::kDoubleU : fe::kFloatU,
                 normal_threshold};
  if (f.motion.slots() != d.info.motion_slots())
    throw std::invalid_argument("the scene's motion keys (" + std::to_string(f.motion.keys.count) +
                                ") are not the dump's (" + std::to_string(d.info.motion.count) +
                                "): the dump was not rendered from this scene");
  f.prims.resize(scene.primitives.size());
  f.displacement.assign(scene.primitives.size(), nullptr);
  tbb::parallel_for(size_t(0), scene.primitives.size(), [&](size_t i) {
    f.prims[i] = primitive_operands(scene, f.motion, i);
    const int32_t di = scene.primitives[i].displacement;
    if (d.info.displacement && di >= 0) f.displacement[i] = &scene.displacements[size_t(di)];
  });
  for (const GridHeader& h : d.grids)
    if (h.prim_id >= scene.primitives.size())
      throw std::invalid_argument("a grid names primitive " + std::to_string(h.prim_id) +
                                  ", which the scene does not have: not this dump's scene");
  DumpBounds b;
  b.u = f.u;
  b.normal_threshold = normal_threshold;
  const size_t n = d.P.size() / 3;
  b.vertex.assign(n, VertexBound{});
  b.P_later.assign(size_t(std::max(0, d.info.motion_slots() - 1)) * n * 3, 0.0f);
  b.raster_x.assign(n, 0.0);
  b.raster_y.assign(n, 0.0);
  tbb::parallel_for(size_t(0), d.grids.size(), [&](size_t g) { grid_bounds(f, d.grids[g], b); });
  return b;
}

}  // namespace reyes
