// The RIB interpreter's state (graphics state stacks, camera, warnings) shared by the request
// handlers: structure and archives (parser.cpp), options (options.cpp), transforms and
// attributes (attributes.cpp, transforms.cpp) and geometry (geometry.cpp).
#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "basis.h"
#include "displacement_requests.h"
#include "motion.h"
#include "request.h"
#include "reyes/scene/rib_parser.h"
#include "subdivision_patches.h"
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
  DisplacementShader displacement;
  double displacement_bound = 0;  // displacementbound "sphere", in bound_space units
  // Attribute "subdivision": "level" (kAutoLevel: by the fit's "tolerance"), subdivision_patches.h
  int subdivision_level = kAutoLevel;
  double subdivision_tolerance = kSubdivisionTolerance;
  std::string bound_space = "object";
  double bound_space_scale = 1;  // bound_space -> camera (not "object": that is per primitive)
};

enum class BlockKind { kFrame, kWorld, kAttribute, kTransform };

struct Block {
  BlockKind kind;
  Attributes attributes;
  MovingMatrix ctm;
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

void add_structure_handlers(HandlerTable& table);     // parser.cpp
void add_option_handlers(HandlerTable& table);        // options.cpp
void add_transform_handlers(HandlerTable& table);     // transforms.cpp
void add_attribute_handlers(HandlerTable& table);     // attributes.cpp
void add_geometry_handlers(HandlerTable& table);      // geometry.cpp
void add_quadric_handlers(HandlerTable& table);       // quadrics.cpp
void add_polygon_handlers(HandlerTable& table);       // polygons.cpp
void add_nurbs_handlers(HandlerTable& table);         // nurbs.cpp
void add_subdivision_handlers(HandlerTable& table);   // subdivision.cpp
void add_motion_handlers(HandlerTable& table);        // motion_requests.cpp
void add_displacement_handlers(HandlerTable& table);  // displacement_requests.cpp
// Requests that may stand inside MotionBegin/MotionEnd: transforms and moving geometry (one
// request per key, each giving the same number of patches).
bool motion_capable(const std::string& request);
bool moving_geometry(const std::string& request);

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

  // The object-to-camera transform at shutter open (column-vector GLM convention:
  // p_camera = M * p): what lights use (they do not move).
  glm::dmat4 object_to_camera() const;
  // Adds a camera-space primitive for an object-space Bezier patch with the current attributes
  // and its object-space primitive variables (`vars`, may be null; the first motion key's are
  // the primitive's); inside a motion block, keeps it as this key's geometry until MotionEnd.
  void add_patch(const Request& r, const BezierPatch<double>& object_patch, float u0, float u1,
                 float v0, float v1, const PrimitiveVariables<double>* vars = nullptr);

  // Transform requests: post-multiply the current transform, or replace it. Inside a motion
  // block each applies to its own key (the block's times become the transform's).
  // `then(k)` is key k post-multiplied by the request's transform (glm::translate(k, v), ...:
  // the same operations as a static transform, so static scenes keep their bits).
  void concat_transform(const Request& r, const std::function<glm::dmat4(const glm::dmat4&)>& then);
  void set_transform(const Request& r, const glm::dmat4& m);
  // MotionBegin / MotionEnd (motion.cpp).
  void begin_motion(const Request& r, std::vector<double> times);
  void end_motion(const Request& r);
  bool in_motion() const { return motion_.has_value(); }
  void count_skipped(const std::string& kind);

  Scene& scene;
  const RibParseOptions& options;
  Attributes attributes;
  MovingMatrix ctm;  // object -> world inside the world; the camera transform before it
  std::map<std::string, MovingMatrix> coordinate_systems;  // CoordinateSystem, as object->world
  bool in_world = false;                                   // between WorldBegin and WorldEnd
  bool world_done = false;    // a WorldEnd was seen: later worlds are ignored
  bool ignore_world = false;  // inside a second world
  // The uniform refinement level the motion block's first SubdivisionMesh chose (-1: none yet).
  int motion_subdivision_level = -1;
  MovingMatrix camera_;  // world -> camera, fixed at WorldBegin

 private:
  bool read_request(Request& r);
  void read_arguments(Tokenizer& tk, Request& r);
  int material_index();
  // The key a request inside the motion block fills (checks its kind and the count).
  size_t motion_key(const Request& r);
  // One primitive from its object-space patch at each of `times` (empty: it does not move).
  void add_primitive(const Request& r, const std::vector<double>& times,
                     const std::vector<BezierPatch<double>>& object_keys, float u0, float u1,
                     float v0, float v1, const PrimitiveVariables<double>* vars);
  // A loud warning when lit surfaces would render black for want of any light.
  void warn_if_lit_surfaces_have_no_light(const std::string& name);

  std::vector<Source> sources_;
  std::vector<Block> blocks_;
  int transform_depth_ = 0;  // open AttributeBegin/TransformBegin blocks
  std::set<std::string> warned_;
  std::vector<std::pair<std::string, int>> skipped_;  // geometry kind, count (first-seen order)
  HandlerTable handlers_;
  std::optional<MotionBlock> motion_;
};

}  // namespace reyes::rib
