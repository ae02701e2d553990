// Attribute requests: colour, sides, orientation, basis, surfaces (materials) and lights.
#include <cmath>

#include "parser_state.h"

namespace reyes::rib {

namespace {

void color(Parser& p, const Request& r) {
  ArgReader a(r);
  std::vector<double> c = a.numbers(3, "r g b");
  a.finish();
  for (int i = 0; i < 3; ++i) p.attributes.color[i] = static_cast<float>(c[i]);
}

void opacity(Parser& p, const Request& r) {
  ArgReader a(r);
  std::vector<double> c = a.numbers(3, "r g b");
  a.finish();
  if (c[0] != 1 || c[1] != 1 || c[2] != 1)
    p.warn_once(r, "opacity", "only opaque surfaces are supported; Opacity ignored");
}

void sides(Parser& p, const Request& r) {
  ArgReader a(r);
  const Value* v = a.peek();
  int n = a.integer("1 or 2");
  a.finish();
  if (n != 1 && n != 2) fail_at(r, *v, "expected 1 or 2, got " + std::to_string(n));
  p.attributes.sides = n;
}

void orientation(Parser& p, const Request& r) {
  ArgReader a(r);
  const Value* v = a.peek();
  std::string o = a.string("orientation");
  a.finish();
  if (o == "outside") {
    p.attributes.orientation = Orientation::kOutside;
  } else if (o == "inside") {
    p.attributes.orientation = Orientation::kInside;
  } else if (o == "lh") {
    p.attributes.orientation = Orientation::kLeftHanded;
  } else if (o == "rh") {
    p.attributes.orientation = Orientation::kRightHanded;
  } else {
    fail_at(r, *v, "expected \"outside\", \"inside\", \"lh\" or \"rh\", got \"" + o + "\"");
  }
}

void reverse_orientation(Parser& p, const Request& r) {
  ArgReader(r).finish();
  Orientation& o = p.attributes.orientation;
  switch (o) {
    case Orientation::kOutside:
      o = Orientation::kInside;
      break;
    case Orientation::kInside:
      o = Orientation::kOutside;
      break;
    case Orientation::kLeftHanded:
      o = Orientation::kRightHanded;
      break;
    case Orientation::kRightHanded:
      o = Orientation::kLeftHanded;
      break;
  }
}

Basis read_basis(const Request& r, ArgReader& a, const char* what) {
  const Value* v = a.peek();
  if (!v) fail_at(r, std::string("missing argument: expected the ") + what);
  if (v->kind == Value::kString && !v->is_array) {
    std::string name = a.string(what);
    Basis b;
    int step;
    if (!basis_by_name(name, b, step))
      fail_at(r, *v,
              "unknown basis \"" + name +
                  "\": expected \"bezier\", \"b-spline\", \"catmull-rom\", \"hermite\", "
                  "\"power\" or an array of 16 numbers");
    return b;
  }
  std::vector<double> m = a.numbers(16, what);
  return basis_from_array(m.data());
}

void basis(Parser& p, const Request& r) {
  ArgReader a(r);
  Basis ub = read_basis(r, a, "u basis");
  const Value* us = a.peek();
  int ustep = a.integer("u step");
  Basis vb = read_basis(r, a, "v basis");
  const Value* vs = a.peek();
  int vstep = a.integer("v step");
  a.finish();
  if (ustep <= 0) fail_at(r, *us, "the u step must be positive");
  if (vstep <= 0) fail_at(r, *vs, "the v step must be positive");
  p.attributes.ubasis = ub;
  p.attributes.vbasis = vb;
  p.attributes.ustep = ustep;
  p.attributes.vstep = vstep;
}

void surface(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("surface shader name");
  std::vector<Param> params = a.params();
  Material m;  // struct defaults for whatever the shader does not use, so materials dedupe
  struct Kind {
    const char* name;
    SurfaceType type;
  };
  static const Kind kinds[] = {{"constant", SurfaceType::kConstant},
                               {"matte", SurfaceType::kMatte},
                               {"plastic", SurfaceType::kPlastic},
                               {"metal", SurfaceType::kMetal},
                               {"defaultsurface", SurfaceType::kDefault},
                               {"shownormal", SurfaceType::kShowNormal},
                               {"showuv", SurfaceType::kShowUV},
                               {"showst", SurfaceType::kShowST},
                               {"showgrid", SurfaceType::kShowGrid},
                               {"showmicropolygon", SurfaceType::kShowMicropolygon},
                               {"showmicropolygons", SurfaceType::kShowMicropolygon}};
  bool found = false;
  for (const Kind& k : kinds)
    if (name == k.name) m.surface = k.type, found = true;
  if (!found) {
    p.warn(r, "unknown surface '" + name + "': using defaultsurface");
    p.attributes.surface = Material();
    return;
  }
  switch (m.surface) {
    case SurfaceType::kMatte:
      m.Ka = 1, m.Kd = 1;
      p.check_params(r, params, {"Ka", "Kd"});
      break;
    case SurfaceType::kPlastic:
      m.Ka = 1, m.Kd = 0.5f, m.Ks = 0.5f, m.roughness = 0.1f;
      p.check_params(r, params, {"Ka", "Kd", "Ks", "roughness", "specularcolor"});
      break;
    case SurfaceType::kMetal:
      m.Ka = 1, m.Ks = 1, m.roughness = 0.1f;
      p.check_params(r, params, {"Ka", "Ks", "roughness"});
      break;
    default:
      p.check_params(r, params, {});
      params.clear();
      break;
  }
  for (const Param& prm : params) {
    if (prm.name == "Ka") m.Ka = static_cast<float>(param_number(r, prm));
    if (prm.name == "Kd" && m.surface != SurfaceType::kMetal)
      m.Kd = static_cast<float>(param_number(r, prm));
    if (prm.name == "Ks") m.Ks = static_cast<float>(param_number(r, prm));
    if (prm.name == "roughness") m.roughness = static_cast<float>(param_number(r, prm));
    if (prm.name == "specularcolor" && m.surface == SurfaceType::kPlastic) {
      std::vector<double> c = param_numbers(r, prm, 3);
      for (int i = 0; i < 3; ++i) m.specularcolor[i] = static_cast<float>(c[i]);
    }
  }
  p.attributes.surface = m;
}

// A light joins the attribute state, which the world inherits from the frame: one declared
// before WorldBegin lights the world (in the coordinate system current when it was declared;
// before WorldBegin the CTM maps that system to camera space). After WorldEnd, or inside an
// ignored second world, nothing is left for it to light.
bool lights_allowed(Parser& p, const Request& r) {
  if (!p.in_world && !p.world_done) return true;
  return p.in_world_or_warn(r);
}

void light_source(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("light shader name");
  // The handle (a number, or a string in newer RIB) precedes the parameter pairs.
  if ((r.args.size() - 1) % 2 == 1) a.handle("a light handle");
  std::vector<Param> params = a.params();
  if (!lights_allowed(p, r)) return;
  Light l;
  if (name == "ambientlight") {
    l.type = LightType::kAmbient;
    p.check_params(r, params, {"intensity", "lightcolor"});
  } else if (name == "distantlight") {
    l.type = LightType::kDistant;
    p.check_params(r, params, {"intensity", "lightcolor", "from", "to"});
  } else if (name == "pointlight") {
    l.type = LightType::kPoint;
    p.check_params(r, params, {"intensity", "lightcolor", "from"});
  } else {
    p.warn(r, "unknown light '" + name + "' skipped");
    p.count_skipped_request(r);
    return;
  }
  double intensity = 1, lightcolor[3] = {1, 1, 1};
  glm::dvec3 from(0, 0, 0), to(0, 0, 1);
  for (const Param& prm : params) {
    if (prm.name == "intensity") intensity = param_number(r, prm);
    if (prm.name == "lightcolor") {
      std::vector<double> c = param_numbers(r, prm, 3);
      for (int i = 0; i < 3; ++i) lightcolor[i] = c[i];
    }
    if (prm.name == "from") {
      std::vector<double> c = param_numbers(r, prm, 3);
      from = glm::dvec3(c[0], c[1], c[2]);
    }
    if (prm.name == "to" && l.type == LightType::kDistant) {
      std::vector<double> c = param_numbers(r, prm, 3);
      to = glm::dvec3(c[0], c[1], c[2]);
    }
  }
  for (int i = 0; i < 3; ++i) l.color[i] = static_cast<float>(intensity * lightcolor[i]);
  glm::dmat4 m = p.object_to_camera();
  glm::dvec4 pos = m * glm::dvec4(from, 1.0);
  if (pos.w != 0) pos /= pos.w;
  glm::dvec3 dir = glm::dmat3(m) * (to - from);
  if (l.type == LightType::kDistant && dir == glm::dvec3(0.0))
    fail_at(r, "distantlight \"from\" and \"to\" are the same point");
  for (int i = 0; i < 3; ++i) {
    l.position[i] = static_cast<float>(pos[i]);
    l.direction[i] = static_cast<float>(dir[i]);
    if (!std::isfinite(l.position[i]) || !std::isfinite(l.direction[i]) ||
        !std::isfinite(l.color[i]))
      fail_at(r,
              "the light's colour, position or direction is not finite as a float (an "
              "overflowing intensity or transform)");
  }
  p.scene.lights.push_back(l);
}

void illuminate(Parser& p, const Request& r) {
  ArgReader a(r);
  a.handle("a light handle");
  a.number("on/off");
  a.finish();
  p.warn_once(r, "Illuminate",
              "Illuminate is ignored: every light of the world lights every surface");
}

// Attribute "subdivision" "level" [n]: SubdivisionMesh's uniform refinement level (0 to 8), or
// -1 for the smallest level whose fitted patches meet "tolerance" [t] (of the mesh's size,
// subdivision_patches.h).
void subdivision_attribute(Parser& p, const Request& r, const std::vector<Param>& params) {
  p.check_params(r, params, {"level", "tolerance"});
  for (const Param& prm : params) {
    if (prm.name == "tolerance") {
      const double t = param_number(r, prm);
      if (!(t > 0) || !std::isfinite(t))
        fail_at(r, prm.value,
                "\"subdivision\" \"tolerance\" must be a positive fraction of the "
                "mesh's size, got " +
                    std::to_string(t));
      p.attributes.subdivision_tolerance = t;
    }
    if (prm.name != "level") continue;
    const double level = param_number(r, prm);
    if (level != std::floor(level) || level < -1 || level > 8)
      fail_at(r, prm.value,
              "\"subdivision\" \"level\" must be an integer from -1 (automatic) to 8, "
              "got " +
                  std::to_string(level));
    p.attributes.subdivision_level = int(level);
  }
}

void attribute(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("attribute name");
  const std::vector<Param> params = a.params();
  if (name == "displacementbound") return displacement_bound_attribute(p, r, params);
  if (name == "subdivision") return subdivision_attribute(p, r, params);
  p.warn_once(r, "attribute " + name, "unsupported Attribute \"" + name + "\" ignored");
}

void geometric_approximation(Parser& p, const Request& r) {
  ArgReader a(r);
  a.string("approximation type");
  a.number("value");
  a.finish();
  p.warn_once(r, "GeometricApproximation", "GeometricApproximation is ignored");
}

}  // namespace

void add_attribute_handlers(HandlerTable& t) {
  t["Color"] = color;
  t["Opacity"] = opacity;
  t["Sides"] = sides;
  t["Orientation"] = orientation;
  t["ReverseOrientation"] = reverse_orientation;
  t["Basis"] = basis;
  t["Surface"] = surface;
  t["LightSource"] = light_source;
  t["Illuminate"] = illuminate;
  t["Attribute"] = attribute;
  t["GeometricApproximation"] = geometric_approximation;
}

}  // namespace reyes::rib
