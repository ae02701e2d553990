// Catmull-Clark test meshes written here (not taken from other projects), and their RIB
// SubdivisionMesh text: closed meshes with vertices of valence 3 to 8, triangle and n-gon faces,
// semi-sharp and infinitely sharp creases, corners, holes and both boundary rules.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "../../reference/scene/rib/subdivision_patches.h"

namespace subdiv_test {

using reyes::Vec3;
using reyes::rib::BoundaryInterpolation;
using reyes::rib::SubdivisionMeshInput;

struct TestMesh {
  std::string name;
  SubdivisionMeshInput mesh;
  bool closed = true;  // no boundary and no hole: the physical check must find no holes
};

inline void PrintTo(const TestMesh& m, std::ostream* os) {
  *os << m.name;
}

inline void add_face(SubdivisionMeshInput& m, std::initializer_list<int> v) {
  m.face_sizes.push_back(int(v.size()));
  for (int i : v) m.face_vertices.push_back(i);
}

inline SubdivisionMeshInput cube() {
  SubdivisionMeshInput m;
  for (int i = 0; i < 8; ++i)
    m.points.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
  // Vertex i = (x, y, z) bits; faces wound outwards.
  add_face(m, {0, 2, 3, 1});
  add_face(m, {4, 5, 7, 6});
  add_face(m, {0, 1, 5, 4});
  add_face(m, {2, 6, 7, 3});
  add_face(m, {0, 4, 6, 2});
  add_face(m, {1, 3, 7, 5});
  return m;
}

// A torus of `nu` x `nv` quads: every vertex has valence 4 (all regular).
inline SubdivisionMeshInput torus(int nu, int nv, double R = 1.0, double r = 0.4) {
  SubdivisionMeshInput m;
  const double pi = 3.14159265358979323846;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double a = 2 * pi * i / nu, b = 2 * pi * j / nv;
      m.points.push_back({(R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a),
                          r * std::sin(b)});
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int i1 = (i + 1) % nu, j1 = (j + 1) % nv;
      add_face(m, {j * nu + i, j1 * nu + i, j1 * nu + i1, j * nu + i1});
    }
  return m;
}

// A lathe of `n` segments and `rings` rings of quads, closed at each end by an n-gon: after one
// refinement each n-gon's centre is a vertex of valence n, its corners have valence 3.
inline SubdivisionMeshInput lathe(int n, int rings) {
  SubdivisionMeshInput m;
  const double pi = 3.14159265358979323846;
  for (int j = 0; j <= rings; ++j) {
    const double phi = pi * (0.15 + 0.7 * j / rings);
    for (int i = 0; i < n; ++i) {
      const double a = 2 * pi * i / n;
      m.points.push_back({std::sin(phi) * std::cos(a), std::sin(phi) * std::sin(a), std::cos(phi)});
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < n; ++i) {
      const int i1 = (i + 1) % n;
      add_face(m, {j * n + i, (j + 1) * n + i, (j + 1) * n + i1, j * n + i1});
    }
  m.face_sizes.push_back(n);  // top cap, wound outwards (+z)
  for (int i = 0; i < n; ++i) m.face_vertices.push_back(i);
  m.face_sizes.push_back(n);  // bottom cap
  for (int i = n - 1; i >= 0; --i) m.face_vertices.push_back(rings * n + i);
  return m;
}

// A tetrahedron: four triangles (each split into three quads by the first refinement).
inline SubdivisionMeshInput tetrahedron() {
  SubdivisionMeshInput m;
  m.points = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  add_face(m, {0, 1, 2});
  add_face(m, {0, 3, 1});
  add_face(m, {0, 2, 3});
  add_face(m, {1, 3, 2});
  return m;
}

// An open, gently curved n x n grid of quads in z = f(x, y).
inline SubdivisionMeshInput sheet(int n) {
  SubdivisionMeshInput m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = 2.0 * i / n - 1, y = 2.0 * j / n - 1;
      m.points.push_back({x, y, 0.3 * std::sin(2 * x) * std::cos(1.5 * y)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      add_face(m, {j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1,
                   (j + 1) * (n + 1) + i});
  return m;
}

inline void crease(SubdivisionMeshInput& m, std::initializer_list<int> chain, float sharpness) {
  const std::vector<int> c(chain);
  for (size_t k = 0; k + 1 < c.size(); ++k) {
    m.crease_edges.push_back(c[k]), m.crease_edges.push_back(c[k + 1]);
    m.crease_sharpness.push_back(sharpness);
  }
}

// Every test mesh: the crack-test set (closed) and the boundary and hole cases.
inline std::vector<TestMesh> test_meshes() {
  std::vector<TestMesh> out;
  out.push_back({"cube", cube()});
  {
    SubdivisionMeshInput m = cube();
    crease(m, {0, 1, 3}, 2.5f);  // semi-sharp
    crease(m, {4, 6}, 10.0f);    // infinitely sharp
    m.corners = {7};
    m.corner_sharpness = {3.0f};
    out.push_back({"cube_creases", m});
  }
  {
    SubdivisionMeshInput m = cube();
    crease(m, {0, 1, 3, 2}, 1.5f);
    m.chaikin = true;
    out.push_back({"cube_chaikin", m});
  }
  out.push_back({"torus", torus(8, 6)});
  out.push_back({"lathe5", lathe(5, 3)});
  out.push_back({"lathe6", lathe(6, 3)});
  out.push_back({"lathe8", lathe(8, 4)});
  out.push_back({"tetrahedron", tetrahedron()});
  {
    SubdivisionMeshInput m = sheet(4);
    m.boundary = BoundaryInterpolation::kEdgeAndCorner;
    m.holes = {5};
    crease(m, {7, 12, 17}, 2.0f);
    out.push_back({"sheet_hole", m, false});
  }
  {
    SubdivisionMeshInput m = sheet(4);
    m.boundary = BoundaryInterpolation::kEdgeAndCorner;
    out.push_back({"sheet_corners", m, false});
  }
  {
    SubdivisionMeshInput m = sheet(3);
    m.boundary = BoundaryInterpolation::kEdgeOnly;
    out.push_back({"sheet_edge_only", m, false});
  }
  return out;
}

// The mesh as a RIB SubdivisionMesh request (3 counts per tag: creasemethod needs a string).
inline std::string to_rib(const SubdivisionMeshInput& m) {
  std::ostringstream s;
  s.precision(17);
  s << "SubdivisionMesh \"catmull-clark\" [";
  for (int n : m.face_sizes) s << n << " ";
  s << "] [";
  for (int v : m.face_vertices) s << v << " ";
  s << "]\n  [";
  std::ostringstream nargs, ints, floats, strings;
  for (size_t k = 0; k < m.crease_sharpness.size(); ++k) {
    s << "\"crease\" ";
    nargs << "2 1 0 ";
    ints << m.crease_edges[2 * k] << " " << m.crease_edges[2 * k + 1] << " ";
    floats << m.crease_sharpness[k] << " ";
  }
  for (size_t k = 0; k < m.corners.size(); ++k) {
    s << "\"corner\" ";
    nargs << "1 1 0 ";
    ints << m.corners[k] << " ";
    floats << m.corner_sharpness[k] << " ";
  }
  if (!m.holes.empty()) {
    s << "\"hole\" ";
    nargs << m.holes.size() << " 0 0 ";
    for (int f : m.holes) ints << f << " ";
  }
  if (m.boundary != BoundaryInterpolation::kNone) {
    s << "\"interpolateboundary\" ";
    nargs << "1 0 0 ";
    ints << (m.boundary == BoundaryInterpolation::kEdgeAndCorner ? 1 : 2) << " ";
  }
  s << "\"creasemethod\" ";
  nargs << "0 0 1 ";
  strings << (m.chaikin ? "\"chaikin\" " : "\"normal\" ");
  s << "] [" << nargs.str() << "] [" << ints.str() << "] [" << floats.str() << "] ["
    << strings.str() << "]\n  \"P\" [";
  for (const Vec3<double>& p : m.points) s << p.x << " " << p.y << " " << p.z << " ";
  s << "]\n";
  return s.str();
}

}  // namespace subdiv_test
