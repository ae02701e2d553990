// Motion in the RIB reader: a transform that moves (its matrix at key times, interpolated
// linearly between them), and the state of an open MotionBegin/MotionEnd block.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "reyes/core/bezier.h"
#include "reyes/core/primitive_variables.h"
#include "reyes/scene/scene_motion.h"

namespace reyes::rib {

// A transform given at key times (ascending); one key and no times when it does not move.
struct MovingMatrix {
  std::vector<double> times;
  std::vector<glm::dmat4> keys{glm::dmat4(1.0)};

  bool moving() const { return keys.size() > 1; }
  // The matrix at time t: linear in its entries between the surrounding keys, clamped outside.
  glm::dmat4 at(double t) const;
  // The inverse at every key.
  MovingMatrix inverse() const;
};

// A patch (or the patches of one PatchMesh) given once per motion key inside a motion block.
struct MovingGeometry {
  std::string request;  // Patch or PatchMesh
  // Per key: the patches in object space and their uv ranges (u0 u1 v0 v1).
  std::vector<std::vector<BezierPatch<double>>> patches;
  std::vector<std::vector<float>> uv;
  // The first key's primitive variables, one per patch (mask 0: none).
  std::vector<PrimitiveVariables<double>> variables;
};

// An open MotionBegin [t0 t1 ...]: its times, where it began, the request kind its first entry
// fixed, and how many entries have come.
struct MotionBlock {
  std::vector<double> times;
  std::string file;
  int line = 0, column = 0;
  std::string request;
  size_t next = 0;
  size_t geometry_key = 0;  // the key the geometry request being read fills
  MovingGeometry geometry;
};

std::string describe_times(const std::vector<double>& times);  // "[0 0.5 1]"

}  // namespace reyes::rib
