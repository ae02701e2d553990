// Displacement requests (displacement_requests.cpp): the shader state the attributes carry and
// what a displaced primitive gets from it.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "reyes/core/displacement.h"

namespace reyes::rib {

class Parser;
struct Param;
struct Request;

// `Displacement` as the attribute state holds it (amounts in shader space).
struct DisplacementShader {
  DisplacementType type = DisplacementType::kNone;
  float amplitude = 0, frequency = 1, Km = 1;
  int map = -1;          // index into Scene::height_maps
  double to_camera = 1;  // shader space -> camera space length scale
};

// Attribute "displacementbound" "sphere" [r] "coordinatesystem" [space].
void displacement_bound_attribute(Parser& p, const Request& r, const std::vector<Param>& params);

// The Displacement of a primitive made now with the current attributes.
Displacement displacement_of_primitive(const Parser& p, const glm::dmat4& object_to_camera,
                                       const float u_range[2], const float v_range[2]);

}  // namespace reyes::rib
