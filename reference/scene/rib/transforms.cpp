// Transform requests. RenderMan uses row vectors (p' = p * M) and premultiplies new transforms
// (CTM = T * CTM). GLM uses column vectors, so a RenderMan matrix M is held as G = M^T and the
// same composition reads CTM_glm = CTM_glm * T_glm.
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "parser_state.h"

namespace reyes::rib {

namespace {

// The 16 numbers as written in the file (row-major RenderMan matrix) as a GLM matrix: file row
// i becomes GLM column i, i.e. the transpose, which is what column vectors need.
glm::dmat4 matrix_from_rib(const std::vector<double>& a) {
  glm::dmat4 g;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) g[i][j] = a[i * 4 + j];
  return g;
}

void identity(Parser& p, const Request& r) {
  ArgReader(r).finish();
  p.set_transform(r, glm::dmat4(1.0));
}

void transform(Parser& p, const Request& r) {
  ArgReader a(r);
  std::vector<double> m = a.numbers(16, "a 4x4 matrix");
  a.finish();
  p.set_transform(r, matrix_from_rib(m));
}

void concat_transform(Parser& p, const Request& r) {
  ArgReader a(r);
  std::vector<double> m = a.numbers(16, "a 4x4 matrix");
  a.finish();
  const glm::dmat4 g = matrix_from_rib(m);
  p.concat_transform(r, [&](const glm::dmat4& k) { return k * g; });
}

void translate(Parser& p, const Request& r) {
  ArgReader a(r);
  double x = a.number("dx"), y = a.number("dy"), z = a.number("dz");
  a.finish();
  p.concat_transform(r, [&](const glm::dmat4& k) { return glm::translate(k, glm::dvec3(x, y, z)); });
}

void rotate(Parser& p, const Request& r) {
  ArgReader a(r);
  double angle = a.number("angle");
  double x = a.number("dx"), y = a.number("dy"), z = a.number("dz");
  a.finish();
  if (x == 0 && y == 0 && z == 0) fail_at(r, "the rotation axis is the zero vector");
  p.concat_transform(r, [&](const glm::dmat4& k) {
    return glm::rotate(k, angle * (3.14159265358979323846 / 180.0), glm::dvec3(x, y, z));
  });
}

void scale(Parser& p, const Request& r) {
  ArgReader a(r);
  double x = a.number("sx"), y = a.number("sy"), z = a.number("sz");
  a.finish();
  p.concat_transform(r, [&](const glm::dmat4& k) { return glm::scale(k, glm::dvec3(x, y, z)); });
}

void coordinate_system(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("coordinate system name");
  a.finish();
  p.coordinate_systems[name] = p.ctm;
}

void coord_sys_transform(Parser& p, const Request& r) {
  ArgReader a(r);
  std::string name = a.string("coordinate system name");
  a.finish();
  auto it = p.coordinate_systems.find(name);
  if (it != p.coordinate_systems.end()) {
    p.ctm = it->second;
  } else if (name == "world") {
    p.ctm = MovingMatrix{};
  } else if (name == "camera") {
    p.ctm = p.in_world ? p.camera_.inverse() : MovingMatrix{};
  } else {
    p.warn(r, "unknown coordinate system \"" + name + "\"; the transform is unchanged");
  }
}

}  // namespace

void add_transform_handlers(HandlerTable& t) {
  t["Identity"] = identity;
  t["Transform"] = transform;
  t["ConcatTransform"] = concat_transform;
  t["Translate"] = translate;
  t["Rotate"] = rotate;
  t["Scale"] = scale;
  t["CoordinateSystem"] = coordinate_system;
  t["CoordSysTransform"] = coord_sys_transform;
}

}  // namespace reyes::rib
