// The RIB interpreter's state (graphics state stacks, camera, warnings) shared by the request
// handlers: structure and archives (parser.cpp), options (options.cpp), transforms and
// attributes (attributes.cpp, transforms.cpp) and geometry (geometry.cpp).
#pragma once

#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "basis.h"
#include "request.h"
#include "reyes/scene/rib_parser.h"
#include "tokenizer.h"

namespace reyes::rib {

enum class Orientation { kOutside, kInside, kLeftHanded, kRightHanded };

// What AttributeBegin saves and AttributeEnd restores (besides the transform).
struct Attributes {
  float color[3] = {1, 1, 1};
  Material surface;  // surface type and its parameters; Cs and Os are filled in per primitive
  int sides = 2;
  Orientation orientation = Orientation::kOutside;
  Basis ubasis = bezier_basis(), vbasis = bezier_basis();
  int ustep = 3, vstep = 3;
};

enum class BlockKind { kFrame, kWorld, kAttribute, kTransform };

struct Block {
  BlockKind kind;
  Attributes attributes;
  glm::dmat4 ctm;
  std::string file;
  int line, column;
};

struct Source {
  std::unique_ptr<Tokenizer> tokenizer;
  std::string dir;  // ReadArchive paths resolve against it
};

class Parser;
using Handler = void (*)(Parser&, const Request&);
using HandlerTable = std::unordered_map<std::string, Handler>;

void add_structure_handlers(HandlerTable& table);  // parser.cpp
void add_option_handlers(HandlerTable& table);     // options.cpp
void add_transform_handlers(HandlerTable& table);  // transforms.cpp
void add_attribute_handlers(HandlerTable& table);  // attributes.cpp
void add_geometry_handlers(HandlerTable& table);   // geometry.cpp

class Parser {
 public:
  Parser(Scene& scene, const RibParseOptions& options);

  // Parses `text` (named `name` in messages) to the end, then checks that every block was
  // closed, reports skipped geometry and derives the camera.
  void run(std::string text, const std::string& name, const std::string& base_dir);

  // Opens `path` as a nested source (ReadArchive).
  void push_archive(const Request& r, const std::string& path);
  const std::string& current_dir() const { return sources_.back().dir; }

  // Prints and records a warning at the request word, counted under the request's name.
  void warn(const Request& r, const std::string& message);
  // Counts a warning under `kind` and prints it at file:line:column.
  void warn_at(const std::string& file, int line, int column, const std::string& kind,
               const std::string& message);
  // Counts every occurrence under the request's name; prints only the first per `key`.
  void warn_once(const Request& r, const std::string& key, const std::string& message);
  // True the first time `key` is seen.
  bool first_time(const std::string& key) { return warned_.insert(key).second; }
  // The request's primitive or light is not rendered (counted in Scene::skipped).
  void count_skipped_request(const Request& r) { ++scene.skipped[r.name]; }
  // Warns once per (request, name) about parameters not in `known`.
  void check_params(const Request& r, const std::vector<Param>& params,
                    std::initializer_list<const char*> known);
  // Options may only change before WorldBegin; warns and returns false otherwise.
  bool options_allowed(const Request& r);
  // Geometry needs a world; warns (once per request), counts the request as skipped and
  // returns false otherwise.
  bool in_world_or_warn(const Request& r);

  void push_block(const Request& r, BlockKind kind);
  void pop_block(const Request& r, BlockKind kind);

  // The object-to-camera transform (column-vector GLM convention: p_camera = M * p).
  glm::dmat4 object_to_camera() const { return camera_ * ctm; }
  // Adds a camera-space primitive for an object-space Bezier patch with the current attributes.
  void add_patch(const Request& r, const BezierPatch<double>& object_patch, float u0, float u1,
                 float v0, float v1);
  void count_skipped(const std::string& kind);

  Scene& scene;
  const RibParseOptions& options;
  Attributes attributes;
  glm::dmat4 ctm{1.0};  // object -> world inside the world; the camera transform before it
  std::map<std::string, glm::dmat4> coordinate_systems;  // CoordinateSystem, as object->world
  bool in_world = false;                                 // between WorldBegin and WorldEnd
  bool world_done = false;    // a WorldEnd was seen: later worlds are ignored
  bool ignore_world = false;  // inside a second world
  glm::dmat4 camera_{1.0};    // world -> camera, fixed at WorldBegin

 private:
  bool read_request(Request& r);
  void read_arguments(Tokenizer& tk, Request& r);
  int material_index();
  // A loud warning when lit surfaces would render black for want of any light.
  void warn_if_lit_surfaces_have_no_light(const std::string& name);

  std::vector<Source> sources_;
  std::vector<Block> blocks_;
  int transform_depth_ = 0;  // open AttributeBegin/TransformBegin blocks
  std::set<std::string> warned_;
  std::vector<std::pair<std::string, int>> skipped_;  // geometry kind, count (first-seen order)
  HandlerTable handlers_;
};

}  // namespace reyes::rib
