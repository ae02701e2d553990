// What must be true of a scene's image whatever the renderer did: a fixture states it in
// fixtures/<stem>.expect.json (docs/verification.md, section 3), from the geometry and shading
// its RIB header promises, and `reyes verify` gates on it. Unlike the oracle (which compares
// the rasterizer with the renderer's own micropolygons) and the image check (which compares
// with an earlier render), these hold independently of the renderer: a render that loses all
// its geometry fails them.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "reyes/frame/image.h"

namespace reyes {

struct ExpectationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ExpectationResult {
  std::string name, why;
  bool passed = false;
  bool applicable = true;  // false when the region holds no whole pixel at this resolution
  uint64_t checked = 0;    // pixels the expectation looked at
  uint64_t failing = 0;    // pixels outside the bounds (or the fraction, for covered_fraction)
  double measured = 0;     // covered_fraction: the fraction; else the worst value seen
  int first_x = -1, first_y = -1;  // first failing pixel
  float first_value = 0;
  std::string detail;  // one line: what was measured against what was expected
};

// Evaluates every expectation of `spec` (the parsed .expect.json) on `image`. Throws
// ExpectationError (naming `source`) when the spec is malformed or names an unknown channel.
// An expectation whose region holds no whole pixel at this resolution is not applicable
// (passed, with applicable = false and the reason in its detail).
std::vector<ExpectationResult> check_expectations(const nlohmann::json& spec, const Image& image,
                                                  const std::string& source);

nlohmann::json expectations_to_json(const std::vector<ExpectationResult>& results);

}  // namespace reyes
