// Arguments shared by the mesh requests (PointsPolygons, PointsGeneralPolygons, SubdivisionMesh
// and the single polygons): integer arrays, vertex indices and the primitive variables the
// shading pipeline does not interpolate yet (mesh_arguments.h).
#include "mesh_arguments.h"

#include <cmath>
#include <cstdio>

namespace reyes::rib {

namespace {

// Per-vertex (or per-face) variables the shading pipeline does not interpolate yet: their size
// is checked, then each is ignored with a warning (once per request kind and variable).
struct IgnoredVariable {
  const char* name;
  size_t numbers;  // per item, unless the declaration says otherwise
  const char* instead;
};
const IgnoredVariable kIgnoredVariables[] = {
    {"N", 3, "the geometric normal is used"},     {"Cs", 3, "the Color attribute is used"},
    {"Os", 3, "the Opacity attribute is used"},   {"st", 2, "texture coordinates are not used"},
    {"s", 1, "texture coordinates are not used"}, {"t", 1, "texture coordinates are not used"}};

// The storage class word of an inline declaration ("varying color Cs"), or "varying".
std::string storage_class(const Param& prm) {
  for (const char* c : {"constant", "uniform", "varying", "vertex", "facevarying"}) {
    const std::string word = c;
    const std::string& d = prm.declaration;
    const size_t at = d.find(word);
    if (at != std::string::npos && (at == 0 || d[at - 1] == ' ') &&
        (at + word.size() < d.size() && d[at + word.size()] == ' '))
      return word;
  }
  return "varying";
}

}  // namespace

std::string plural(size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many.empty() ? one + "s" : many);
}

// An array of non-negative integers (a bare number counts as an array of one), each at least
// `min`.
std::vector<int> read_integers(const Request& r, ArgReader& a, const char* what, int min) {
  const Value* v = a.peek();
  if (!v) fail_at(r, std::string("missing argument: expected an array of integers (") + what + ")");
  if (!v->is_numeric())
    fail_at(r, *v,
            std::string("expected an array of integers (") + what + "), got " + v->describe());
  std::vector<int> out;
  for (size_t i = 0; i < v->numbers.size(); ++i) {
    const double x = v->numbers[i];
    if (x != std::floor(x) || x < min || x > 1e9) {
      char got[40];
      std::snprintf(got, sizeof got, "%.9g", x);
      fail_at(r, *v,
              std::string(what) + " entry " + std::to_string(i) + " is " + got +
                  ": expected an integer of at least " + std::to_string(min));
    }
    out.push_back(int(x));
  }
  a.numbers(v->numbers.size(), what);  // consumes it
  return out;
}

size_t sum_of(const std::vector<int>& counts) {
  size_t sum = 0;
  for (int c : counts) sum += size_t(c);
  return sum;
}

void ignore_variables(Parser& p, const Request& r, const std::vector<Param>& params,
                      const ClassSizes& sizes) {
  for (const Param& prm : params) {
    for (const IgnoredVariable& var : kIgnoredVariables) {
      if (prm.name != var.name) continue;
      const std::string cls = storage_class(prm);
      const size_t items = cls == "constant"      ? 1
                           : cls == "uniform"     ? sizes.uniform
                           : cls == "facevarying" ? sizes.facevarying
                                                  : sizes.vertex;
      const Value& v = prm.value;
      if (!v.is_numeric() || v.numbers.size() != items * var.numbers)
        fail_at(r, v,
                "\"" + prm.name + "\" (" + cls + ") needs " + std::to_string(items * var.numbers) +
                    " numbers (" + std::to_string(items) + " x " + std::to_string(var.numbers) +
                    "), got " + (v.is_numeric() ? std::to_string(v.numbers.size()) : v.describe()));
      p.warn_once(r, "ignored " + r.name + " " + prm.name,
                  r.name + ": \"" + prm.name + "\" (" + cls +
                      ") is not interpolated by the shading pipeline yet: ignored; " + var.instead);
    }
  }
}

// Checks the vertex indices of a mesh against its point count; fails at the index array.
void check_indices(const Request& r, const Value& at, const std::vector<int>& ids, size_t points) {
  for (size_t i = 0; i < ids.size(); ++i)
    if (size_t(ids[i]) >= points)
      fail_at(r, at,
              "vertex index " + std::to_string(ids[i]) + " (entry " + std::to_string(i) +
                  ") is out of range: \"P\" holds " + plural(points, "vertex", "vertices") +
                  " (indices 0 to " + std::to_string(points == 0 ? 0 : points - 1) + ")");
}

}  // namespace reyes::rib
