// Displacement requests: `Displacement` with the built-in shaders (reyes/core/displacement.h)
// and `Attribute "displacementbound"`, and what each displaced primitive gets from them.
#include "displacement_requests.h"

#include <cmath>
#include <filesystem>
#include <glm/glm.hpp>

#include "parser_state.h"
#include "reyes/io/image_io.h"

namespace reyes::rib {
namespace {

// The largest factor by which `m` stretches a length (its largest singular value, by power
// iteration on m^T m): a displacement bound must hold in every direction.
double largest_stretch(const glm::dmat3& m) {
  const glm::dmat3 a = glm::transpose(m) * m;
  glm::dvec3 x(1.0, 0.7, 0.4);
  double lambda = 0;
  for (int i = 0; i < 64; ++i) {
    const glm::dvec3 y = a * x;
    const double n = glm::length(y);
    if (!(n > 0)) return 0;
    lambda = n / glm::length(x);
    x = y / n;
  }
  return std::sqrt(lambda);
}

// The length scale of `m`: the cube root of its volume change (exact for rotations and uniform
// scales, which are what displacement amounts are written for).
double length_scale(const glm::dmat3& m) {
  return std::cbrt(std::fabs(glm::determinant(m)));
}

int load_height_map(Parser& p, const Request& r, const Param& prm, const std::string& name) {
  std::filesystem::path fp(name);
  std::string path = name;
  if (fp.is_relative() && p.current_dir() != ".")
    path = (std::filesystem::path(p.current_dir()) / fp).string();
  for (size_t i = 0; i < p.scene.height_maps.size(); ++i)
    if (p.scene.height_maps[i].path == path) return int(i);
  Image img;
  try {
    img = read_exr(path);
  } catch (const std::exception& e) {
    fail_at(r, prm.line, prm.column, "cannot read height map '" + path + "': " + e.what());
  }
  if (img.width <= 0 || img.height <= 0 || img.channels.empty())
    fail_at(r, prm.line, prm.column, "height map '" + path + "' has no pixels");
  int c = img.channel_index("Y");
  if (c < 0) c = img.channel_index("R");
  if (c < 0) c = 0;
  HeightMap map;
  map.path = path;
  map.width = img.width;
  map.height = img.height;
  map.offset = uint32_t(p.scene.texels.size());
  if (p.scene.texels.size() + size_t(img.width) * size_t(img.height) > size_t(UINT32_MAX))
    fail_at(r, prm.line, prm.column, "height maps exceed 2^32 texels in all");
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float h = img.at(x, y, c);
      if (!std::isfinite(h))
        fail_at(r, prm.line, prm.column,
                "height map '" + path + "' has a non-finite texel at (" + std::to_string(x) + ", " +
                    std::to_string(y) + ")");
      p.scene.texels.push_back(h);
    }
  p.scene.height_maps.push_back(map);
  return int(p.scene.height_maps.size()) - 1;
}

void displacement(Parser& p, const Request& r) {
  ArgReader a(r);
  const std::string name = a.string("displacement shader name");
  const std::vector<Param> params = a.params();
  DisplacementShader d;
  if (name == "null" || name.empty()) {
    p.attributes.displacement = d;
    return;
  }
  if (name == "bumps") {
    d.type = DisplacementType::kBumps;
    d.amplitude = 0.1f;
    d.frequency = 4;
    p.check_params(r, params, {"amplitude", "frequency"});
    for (const Param& prm : params) {
      if (prm.name == "amplitude") d.amplitude = float(param_number(r, prm));
      if (prm.name == "frequency") d.frequency = float(param_number(r, prm));
    }
  } else if (name == "heightmap") {
    d.type = DisplacementType::kHeightMap;
    p.check_params(r, params, {"texturename", "Km"});
    bool have_map = false;
    for (const Param& prm : params) {
      if (prm.name == "Km") d.Km = float(param_number(r, prm));
      if (prm.name == "texturename") {
        d.map = load_height_map(p, r, prm, param_string(r, prm));
        have_map = true;
      }
    }
    if (!have_map) fail_at(r, "Displacement \"heightmap\" needs \"texturename\" (an OpenEXR file)");
  } else {
    p.warn(r, "unknown displacement '" + name + "': not displaced");
    p.attributes.displacement = d;
    return;
  }
  if (!std::isfinite(d.amplitude) || !std::isfinite(d.frequency) || !std::isfinite(d.Km))
    fail_at(r, "the displacement's parameters are not finite as floats");
  // Amounts are in shader space: the coordinate system current here.
  d.to_camera = length_scale(glm::dmat3(p.object_to_camera()));
  p.attributes.displacement = d;
}

}  // namespace

void displacement_bound_attribute(Parser& p, const Request& r, const std::vector<Param>& params) {
  p.check_params(r, params, {"sphere", "coordinatesystem"});
  for (const Param& prm : params) {
    if (prm.name == "sphere") {
      const double radius = param_number(r, prm);
      if (!std::isfinite(radius) || radius < 0)
        fail_at(r, prm.line, prm.column,
                "displacementbound \"sphere\" must be a finite radius >= 0");
      p.attributes.displacement_bound = radius;
    }
    if (prm.name == "coordinatesystem") {
      const std::string space = param_string(r, prm);
      if (space != "object" && space != "shader" && space != "world" && space != "camera" &&
          space != "current" && !p.coordinate_systems.count(space))
        fail_at(r, prm.line, prm.column,
                "unknown displacementbound coordinate system '" + space +
                    "' (object, shader, world, camera, current or a CoordinateSystem name)");
      p.attributes.bound_space = space;
      // Fixed now, as RenderMan does: later transforms do not change the bound.
      glm::dmat4 to_camera(1.0);
      if (space == "object" || space == "shader")
        to_camera = p.object_to_camera();
      else if (space == "world")
        to_camera = p.camera_.at(0.0);
      else if (space != "camera" && space != "current")
        to_camera = p.camera_.at(0.0) * p.coordinate_systems.at(space).at(0.0);
      p.attributes.bound_space_scale = largest_stretch(glm::dmat3(to_camera));
    }
  }
}

Displacement displacement_of_primitive(const Parser& p, const glm::dmat4& object_to_camera,
                                       const float u_range[2], const float v_range[2]) {
  const DisplacementShader& s = p.attributes.displacement;
  Displacement d;
  d.type = s.type;
  d.amplitude = s.amplitude;
  d.frequency = s.frequency;
  d.Km = s.Km;
  if (s.map >= 0) {
    const HeightMap& m = p.scene.height_maps[size_t(s.map)];
    d.map_offset = m.offset;
    d.map_width = m.width;
    d.map_height = m.height;
  }
  d.to_camera = float(s.to_camera);
  // The bound's space: "object" (the default) is the primitive's own.
  const double scale = p.attributes.bound_space == "object"
                           ? largest_stretch(glm::dmat3(object_to_camera))
                           : p.attributes.bound_space_scale;
  d.bound = float(p.attributes.displacement_bound * scale);
  for (int i = 0; i < 2; ++i) d.s_range[i] = u_range[i], d.t_range[i] = v_range[i];
  return d;
}

void add_displacement_handlers(HandlerTable& t) {
  t["Displacement"] = displacement;
}

}  // namespace reyes::rib
