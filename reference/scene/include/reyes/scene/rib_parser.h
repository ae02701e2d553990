// Reads the documented RIB subset (docs/rib-subset.md) into a reyes::Scene.
#pragma once

#include <cstddef>
#include <ostream>
#include <stdexcept>
#include <string>

#include "reyes/scene/scene.h"

namespace reyes {

// Bad input: the message already reads "file:line:column: error: what was expected".
struct RibError : std::runtime_error {
  RibError(const std::string& message, std::string file_, int line_, int column_)
      : std::runtime_error(message), file(std::move(file_)), line(line_), column(column_) {}
  std::string file;
  int line, column;
};

struct RibParseOptions {
  std::ostream* warnings = nullptr;  // where warnings are printed as they arise (may be null)
  int max_nesting = 64;              // Attribute/Transform/archive nesting limit
  // Patches one SubdivisionMesh may become (its level is lowered to fit, with a warning).
  size_t max_subdivision_patches = size_t(1) << 22;
};

Scene parse_rib_file(const std::string& path, const RibParseOptions& options = {});
// `name` stands for the file in messages; ReadArchive paths resolve against `base_dir`.
Scene parse_rib_string(const std::string& text, const std::string& name,
                       const RibParseOptions& options = {}, const std::string& base_dir = ".");

}  // namespace reyes
