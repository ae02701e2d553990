// Arguments shared by the mesh requests (PointsPolygons, PointsGeneralPolygons, SubdivisionMesh
// and the single polygons): integer arrays, vertex indices and the primitive variables
// (mesh_arguments.h).
#include "mesh_arguments.h"

#include <cmath>
#include <cstdio>

namespace reyes::rib {

namespace {

// The storage class word of an inline declaration ("varying color Cs"), or "varying".
StorageClass storage_class(const Param& prm) {
  static const std::pair<const char*, StorageClass> kWords[] = {
      {"constant", StorageClass::kConstant},
      {"uniform", StorageClass::kUniform},
      {"varying", StorageClass::kVarying},
      {"vertex", StorageClass::kVertex},
      {"facevarying", StorageClass::kFaceVarying}};
  for (const auto& [word_c, cls] : kWords) {
    const std::string word = word_c;
    const std::string& d = prm.declaration;
    const size_t at = d.find(word);
    if (at != std::string::npos && (at == 0 || d[at - 1] == ' ') &&
        (at + word.size() < d.size() && d[at + word.size()] == ' '))
      return cls;
  }
  return StorageClass::kVarying;
}

const char* class_name(StorageClass c) {
  switch (c) {
    case StorageClass::kConstant:
      return "constant";
    case StorageClass::kUniform:
      return "uniform";
    case StorageClass::kVertex:
      return "vertex";
    case StorageClass::kFaceVarying:
      return "facevarying";
    default:
      return "varying";
  }
}

size_t class_items(StorageClass c, const ClassSizes& sizes) {
  switch (c) {
    case StorageClass::kConstant:
      return 1;
    case StorageClass::kUniform:
      return sizes.uniform;
    case StorageClass::kFaceVarying:
      return sizes.facevarying;
    default:
      return sizes.vertex;
  }
}

// The variable `prm` holds, `width` numbers per item, its size checked against its class.
MeshVariable read_variable(const Request& r, const Param& prm, int width, const ClassSizes& sizes) {
  MeshVariable var;
  var.given = true;
  var.storage = storage_class(prm);
  var.width = width;
  const size_t items = class_items(var.storage, sizes), needed = items * size_t(width);
  const Value& v = prm.value;
  if (!v.is_numeric() || v.numbers.size() != needed)
    fail_at(r, v,
            "\"" + prm.name + "\" (" + class_name(var.storage) + ") needs " +
                std::to_string(needed) + " numbers (" + std::to_string(items) + " x " +
                std::to_string(width) + "), got " +
                (v.is_numeric() ? std::to_string(v.numbers.size()) : v.describe()));
  var.values = v.numbers;
  return var;
}

// "s" and "t" as one 2-wide variable.
MeshVariable combine_s_t(const MeshVariable& s, const MeshVariable& t) {
  MeshVariable st;
  st.given = true;
  st.storage = s.storage;
  st.width = 2;
  for (size_t i = 0; i < s.values.size(); ++i) {
    st.values.push_back(s.values[i]);
    st.values.push_back(t.values[i]);
  }
  return st;
}

}  // namespace

Vec3<double> MeshVariable::item(size_t i) const {
  const double* x = values.data() + i * size_t(width);
  return width == 3 ? Vec3<double>(x[0], x[1], x[2]) : Vec3<double>(x[0], x[1], 0);
}

Vec3<double> MeshVariable::at(size_t face, size_t corner, size_t vertex) const {
  switch (storage) {
    case StorageClass::kConstant:
      return item(0);
    case StorageClass::kUniform:
      return item(face);
    case StorageClass::kFaceVarying:
      return item(corner);
    default:
      return item(vertex);
  }
}

uint32_t MeshVariables::mask() const {
  return (Cs.given ? kVariableCs : 0u) | (N.given ? kVariableN : 0u) |
         (st.given ? kVariableSt : 0u);
}

MeshVariables read_variables(Parser& p, const Request& r, const std::vector<Param>& params,
                             const ClassSizes& sizes) {
  MeshVariables out;
  MeshVariable s, t;
  for (const Param& prm : params) {
    if (prm.name == "Cs") out.Cs = read_variable(r, prm, 3, sizes);
    if (prm.name == "N") out.N = read_variable(r, prm, 3, sizes);
    if (prm.name == "st") out.st = read_variable(r, prm, 2, sizes);
    if (prm.name == "s") s = read_variable(r, prm, 1, sizes);
    if (prm.name == "t") t = read_variable(r, prm, 1, sizes);
    if (prm.name == "Os") {
      read_variable(r, prm, 3, sizes);
      p.warn_once(r, "ignored " + r.name + " Os",
                  r.name + ": \"Os\" is ignored: only opaque surfaces are rendered");
    }
  }
  if (!out.st.given && (s.given || t.given)) {
    if (s.given && t.given && s.storage == t.storage)
      out.st = combine_s_t(s, t);
    else
      p.warn_once(r, "ignored " + r.name + " s t",
                  r.name +
                      ": \"s\" and \"t\" are used together, of one storage class (or "
                      "\"st\"): ignored");
  }
  return out;
}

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
