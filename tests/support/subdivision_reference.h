// The tests' own OpenSubdiv view of a test mesh, independent of the renderer's conversion
// (reference/scene/rib/subdivision_patches.cpp): a Far refiner of the base mesh, built here from
// the mesh's tags, and Bfr's limit surface on it at its deepest approximation, evaluated at a
// patch's (s, t) through the patch's Ptex place.
#pragma once

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "subdivision_meshes.h"

namespace subdiv_test {

class LimitReference {
 public:
  explicit LimitReference(const SubdivisionMeshInput& m) {
    using namespace OpenSubdiv;
    Far::TopologyDescriptor d;
    d.numVertices = int(m.points.size());
    d.numFaces = int(m.face_sizes.size());
    d.numVertsPerFace = m.face_sizes.data();
    d.vertIndicesPerFace = m.face_vertices.data();
    d.numCreases = int(m.crease_sharpness.size());
    d.creaseVertexIndexPairs = m.crease_edges.data();
    d.creaseWeights = m.crease_sharpness.data();
    d.numCorners = int(m.corners.size());
    d.cornerVertexIndices = m.corners.data();
    d.cornerWeights = m.corner_sharpness.data();
    d.numHoles = int(m.holes.size());
    d.holeIndices = m.holes.data();
    Sdc::Options o;
    o.SetVtxBoundaryInterpolation(m.boundary == BoundaryInterpolation::kNone
                                      ? Sdc::Options::VTX_BOUNDARY_NONE
                                  : m.boundary == BoundaryInterpolation::kEdgeOnly
                                      ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                      : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
    o.SetCreasingMethod(m.chaikin ? Sdc::Options::CREASE_CHAIKIN : Sdc::Options::CREASE_UNIFORM);
    using F = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    refiner_.reset(F::Create(d, F::Options(Sdc::SCHEME_CATMARK, o)));
    Bfr::SurfaceFactory::Options fo;
    fo.SetApproxLevelSmooth(10).SetApproxLevelSharp(10);
    factory_ = std::make_unique<Bfr::RefinerSurfaceFactory<>>(*refiner_, fo);
    for (const Vec3<double>& p : m.points) points_.insert(points_.end(), {p.x, p.y, p.z});
  }

  OpenSubdiv::Far::TopologyRefiner& refiner() { return *refiner_; }

  // The limit surface at a patch's (s, t), and its normal du x dv; false where the base face
  // has no limit surface.
  bool limit(const reyes::rib::PtexPlace& at, double s, double t, Vec3<double>& P,
             Vec3<double>* N = nullptr) const {
    const Face& face = face_of(at.base_face);
    if (!face.has_limit) return false;
    double xy[2], uv[2];
    for (int i = 0; i < 2; ++i) xy[i] = at.origin[i] + s * at.axis_s[i] + t * at.axis_t[i];
    if (face.surface.GetParameterization().HasSubFaces())
      face.surface.GetParameterization().ConvertNormalizedSubFaceToCoord(at.subface, xy, uv);
    else
      uv[0] = xy[0], uv[1] = xy[1];
    double p[3], du[3], dv[3];
    face.surface.Evaluate(uv, face.patch_points.data(), 3, p, du, dv);
    P = {p[0], p[1], p[2]};
    if (N)
      *N = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2],
            du[0] * dv[1] - du[1] * dv[0]};
    return true;
  }

  // |dP/ds| and |dP/dt| of the limit surface at the patch's (s, t), by central differences.
  void derivative_lengths(const reyes::rib::PtexPlace& at, double s, double t, double& ds,
                          double& dt) const {
    const double h = 1e-5;
    const auto length = [&](double s0, double t0, double s1, double t1) {
      Vec3<double> a, b;
      limit(at, s0, t0, a);
      limit(at, s1, t1, b);
      const Vec3<double> d = b - a;
      return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) /
             (std::fabs(s1 - s0) + std::fabs(t1 - t0));
    };
    ds = length(std::max(0.0, s - h), t, std::min(1.0, s + h), t);
    dt = length(s, std::max(0.0, t - h), s, std::min(1.0, t + h));
  }

 private:
  struct Face {
    bool has_limit = false;
    OpenSubdiv::Bfr::Surface<double> surface;
    std::vector<double> patch_points;
  };

  const Face& face_of(int base_face) const {
    auto [it, fresh] = faces_.try_emplace(base_face);
    Face& face = it->second;
    // A face the mesh does not have (a wrong Ptex place) has no surface, rather than one read
    // past the mesh's arrays.
    if (fresh && base_face >= 0 && base_face < refiner_->GetLevel(0).GetNumFaces()) {
      face.has_limit = factory_->InitVertexSurface(base_face, &face.surface);
      if (face.has_limit) {
        face.patch_points.resize(size_t(face.surface.GetNumPatchPoints()) * 3);
        face.surface.PreparePatchPoints(points_.data(), 3, face.patch_points.data(), 3);
      }
    }
    return face;
  }

  std::unique_ptr<OpenSubdiv::Far::TopologyRefiner> refiner_;
  std::unique_ptr<OpenSubdiv::Bfr::RefinerSurfaceFactory<>> factory_;
  std::vector<double> points_;
  mutable std::map<int, Face> faces_;
};

}  // namespace subdiv_test
