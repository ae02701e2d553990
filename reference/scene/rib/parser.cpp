// The RIB interpreter: reads requests from a stack of sources (the file and its ReadArchives),
// dispatches them to the handlers, and implements the block structure (Frame, World,
// Attribute, Transform) and the public entry points.
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "parser_state.h"

namespace reyes::rib {

namespace {

const char* block_begin_name(BlockKind k) {
  switch (k) {
    case BlockKind::kFrame:
      return "FrameBegin";
    case BlockKind::kWorld:
      return "WorldBegin";
    case BlockKind::kAttribute:
      return "AttributeBegin";
    case BlockKind::kTransform:
      return "TransformBegin";
  }
  return "?";
}

const char* block_end_name(BlockKind k) {
  switch (k) {
    case BlockKind::kFrame:
      return "FrameEnd";
    case BlockKind::kWorld:
      return "WorldEnd";
    case BlockKind::kAttribute:
      return "AttributeEnd";
    case BlockKind::kTransform:
      return "TransformEnd";
  }
  return "?";
}

// RenderMan requests this subset knows but does not implement: warned about and skipped.
const char* const kUnsupportedRequests[] = {"CropWindow",
                                            "Quantize",
                                            "Imager",
                                            "Atmosphere",
                                            "Interior",
                                            "Exterior",
                                            "Deformation",
                                            "TextureCoordinates",
                                            "Matte",
                                            "ShadingInterpolation",
                                            "SolidBegin",
                                            "SolidEnd",
                                            "ObjectBegin",
                                            "ObjectEnd",
                                            "ObjectInstance",
                                            "AreaLightSource",
                                            "RelativeDetail",
                                            "Detail",
                                            "DetailRange",
                                            "Perspective",
                                            "Skew",
                                            "MakeTexture",
                                            "MakeShadow",
                                            "MakeBump",
                                            "MakeLatLongEnvironment",
                                            "MakeCubeFaceEnvironment",
                                            "ColorSamples",
                                            "Bound",
                                            "PixelVariance",
                                            "ErrorHandler",
                                            "ArchiveBegin",
                                            "ArchiveEnd",
                                            "Resource",
                                            "ResourceBegin",
                                            "ResourceEnd",
                                            "IfBegin",
                                            "IfEnd",
                                            "Else",
                                            "ElseIf",
                                            "Camera",
                                            "DisplayChannel",
                                            "System"};

bool is_numeric_spelling(const std::string& s) {
  size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  return i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.');
}

std::string read_file(const std::string& path, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "is a directory, not a RIB file";
    return {};
  }
  // A device or a FIFO (/dev/zero, /dev/stdin) would be read forever or block.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    error = "is not a regular file";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open file (" + std::string(std::strerror(errno)) + ")";
    return {};
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    error = "cannot read file";
    return {};
  }
  return ss.str();
}

std::string parent_dir(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  return dir.empty() ? "." : dir;
}

}  // namespace

Parser::Parser(Scene& s, const RibParseOptions& o) : scene(s), options(o) {
  scene.materials.assign(1, Material());  // index 0: defaultsurface, Cs 1 1 1
  for (const char* name : kUnsupportedRequests)
    handlers_[name] = [](Parser& p, const Request& r) {
      p.warn_once(r, "unsupported request " + r.name, "'" + r.name + "' is not supported; ignored");
    };
  add_structure_handlers(handlers_);
  add_option_handlers(handlers_);
  add_transform_handlers(handlers_);
  add_attribute_handlers(handlers_);
  add_geometry_handlers(handlers_);
  add_quadric_handlers(handlers_);
  add_polygon_handlers(handlers_);
  add_nurbs_handlers(handlers_);
  add_subdivision_handlers(handlers_);
  add_motion_handlers(handlers_);
  add_displacement_handlers(handlers_);
}

void Parser::warn_at(const std::string& file, int line, int column, const std::string& kind,
                     const std::string& message) {
  ++scene.warning_counts[kind];
  std::string text = location_prefix(file, line, column) + "warning: " + message;
  if (options.warnings) *options.warnings << text << '\n';
  scene.warnings.push_back(std::move(text));
}

void Parser::warn(const Request& r, const std::string& message) {
  warn_at(r.file, r.line, r.column, r.name, message);
}

void Parser::warn_once(const Request& r, const std::string& key, const std::string& message) {
  if (first_time(key))
    warn(r, message);
  else
    ++scene.warning_counts[r.name];
}

void Parser::check_params(const Request& r, const std::vector<Param>& params,
                          std::initializer_list<const char*> known) {
  for (const Param& p : params) {
    bool found = false;
    for (const char* k : known) found = found || p.name == k;
    if (found) continue;
    if (first_time("param " + r.name + "\n" + p.name))
      warn_at(r.file, p.line, p.column, r.name,
              r.name + ": unknown parameter \"" + p.name + "\" ignored");
    else
      ++scene.warning_counts[r.name];
  }
}

bool Parser::options_allowed(const Request& r) {
  if (!in_world && !world_done) return true;
  warn_once(r, "late option " + r.name,
            r.name + ": options cannot change after WorldBegin; ignored");
  return false;
}

bool Parser::in_world_or_warn(const Request& r) {
  if (in_world && !ignore_world) return true;
  count_skipped_request(r);
  if (!in_world)
    warn_once(r, "outside world " + r.name, r.name + " outside WorldBegin/WorldEnd is ignored");
  return false;
}

void Parser::count_skipped(const std::string& kind) {
  for (auto& entry : skipped_)
    if (entry.first == kind) {
      ++entry.second;
      return;
    }
  skipped_.emplace_back(kind, 1);
}

void Parser::push_block(const Request& r, BlockKind kind) {
  bool transform_block = kind == BlockKind::kAttribute || kind == BlockKind::kTransform;
  if (transform_block && transform_depth_ >= options.max_nesting)
    fail_at(r, "nesting deeper than the limit of " + std::to_string(options.max_nesting) +
                   " AttributeBegin/TransformBegin blocks");
  blocks_.push_back(Block{kind, attributes, ctm, r.file, r.line, r.column});
  if (transform_block) ++transform_depth_;
}

void Parser::pop_block(const Request& r, BlockKind kind) {
  if (blocks_.empty())
    fail_at(r, std::string("unbalanced ") + block_end_name(kind) + ": no matching " +
                   block_begin_name(kind));
  const Block& top = blocks_.back();
  if (top.kind != kind)
    fail_at(r, std::string("unbalanced ") + block_end_name(kind) +
                   ": the innermost open block is " + block_begin_name(top.kind) + " at " +
                   top.file + ":" + std::to_string(top.line) + " (expected " +
                   block_end_name(top.kind) + ")");
  if (kind != BlockKind::kTransform) attributes = top.attributes;
  ctm = top.ctm;
  if (kind == BlockKind::kAttribute || kind == BlockKind::kTransform) --transform_depth_;
  blocks_.pop_back();
}

void Parser::push_archive(const Request& r, const std::string& name) {
  std::filesystem::path p(name);
  std::string path = name;
  if (p.is_relative() && current_dir() != ".")
    path = (std::filesystem::path(current_dir()) / p).string();
  if (static_cast<int>(sources_.size()) > options.max_nesting)
    fail_at(r, "ReadArchive nesting deeper than the limit of " +
                   std::to_string(options.max_nesting) + " (recursive archive?)");
  std::string error;
  std::string text = read_file(path, error);
  if (!error.empty()) fail_at(r, "cannot read archive '" + path + "': " + error);
  sources_.push_back(Source{std::make_unique<Tokenizer>(std::move(text), path), parent_dir(path)});
}

void Parser::read_arguments(Tokenizer& tk, Request& r) {
  // Both renderers compute in float: a number must stay finite as a float (1e39 is a finite
  // double but an infinite float).
  auto check_number = [&](const Token& t) {
    if (std::isfinite(t.number) && std::fabs(t.number) <= double(FLT_MAX)) return;
    std::string what =
        std::isfinite(t.number)
            ? "number " + t.text + " is out of range for a float (largest 3.40282347e+38)"
        : is_numeric_spelling(t.text) && !std::isnan(t.number)
            ? "number " + t.text + " is out of range (overflows a double)"
            : "invalid number '" + t.text + "': NaN and infinity are not allowed";
    throw_rib_error(tk.file(), t.line, t.column, r.name + ": " + what);
  };
  for (;;) {
    const Token& t = tk.peek();
    if (t.type == TokenType::kWord || t.type == TokenType::kEnd) return;
    Token tok = tk.next();
    Value v;
    v.line = tok.line;
    v.column = tok.column;
    if (tok.type == TokenType::kNumber) {
      check_number(tok);
      v.numbers.push_back(tok.number);
    } else if (tok.type == TokenType::kString) {
      v.kind = Value::kString;
      v.strings.push_back(std::move(tok.text));
    } else if (tok.type == TokenType::kArrayEnd) {
      throw_rib_error(tk.file(), tok.line, tok.column,
                      r.name + ": unexpected ']' without a matching '['");
    } else {  // '['
      v.is_array = true;
      bool typed = false;
      for (;;) {
        const Token& e = tk.peek();
        if (e.type == TokenType::kArrayEnd) {
          tk.next();
          break;
        }
        if (e.type == TokenType::kWord || e.type == TokenType::kEnd ||
            e.type == TokenType::kArrayBegin)
          throw_rib_error(tk.file(), tok.line, tok.column,
                          r.name + ": unterminated array: expected ']' before " + describe(e) +
                              " at line " + std::to_string(e.line));
        Token el = tk.next();
        Value::Kind kind = el.type == TokenType::kNumber ? Value::kNumber : Value::kString;
        if (typed && kind != v.kind)
          throw_rib_error(tk.file(), el.line, el.column,
                          r.name + ": array mixes numbers and strings (got " + describe(el) + ")");
        typed = true;
        v.kind = kind;
        if (kind == Value::kNumber) {
          check_number(el);
          v.numbers.push_back(el.number);
        } else {
          v.strings.push_back(std::move(el.text));
        }
      }
    }
    r.args.push_back(std::move(v));
  }
}

bool Parser::read_request(Request& r) {
  for (;;) {
    Tokenizer& tk = *sources_.back().tokenizer;
    const Token& t = tk.peek();
    if (t.type == TokenType::kEnd) {
      if (sources_.size() == 1) return false;
      sources_.pop_back();
      continue;
    }
    if (t.type != TokenType::kWord)
      throw_rib_error(tk.file(), t.line, t.column, "expected a request name, got " + describe(t));
    Token word = tk.next();
    r.name = std::move(word.text);
    r.file = tk.file();
    r.line = word.line;
    r.column = word.column;
    r.args.clear();
    read_arguments(tk, r);
    return true;
  }
}

void Parser::run(std::string text, const std::string& name, const std::string& base_dir) {
  scene.source_path = name;
  sources_.push_back(Source{std::make_unique<Tokenizer>(std::move(text), name), base_dir});
  Request r;
  while (read_request(r)) {
    if (in_motion() && r.name != "MotionEnd" && !motion_capable(r.name))
      fail_at(r, "not allowed inside MotionBegin/MotionEnd (opened at " + motion_->file + ":" +
                     std::to_string(motion_->line) + "): only transforms and geometry can move");
    // A geometry request inside a motion block fills the next key (transforms take theirs
    // themselves, in concat_transform and set_transform).
    if (in_motion() && moving_geometry(r.name)) motion_->geometry_key = motion_key(r);
    auto it = handlers_.find(r.name);
    if (it != handlers_.end()) {
      it->second(*this, r);
    } else {
      warn(r, "unknown request '" + r.name + "'; skipped with its arguments");
    }
  }
  if (in_motion())
    throw_rib_error(motion_->file, motion_->line, motion_->column,
                    "MotionBegin is never closed: expected MotionEnd before the end of " + name);
  if (!blocks_.empty()) {
    const Block& b = blocks_.back();
    throw_rib_error(b.file, b.line, b.column,
                    std::string(block_begin_name(b.kind)) + " is never closed: expected " +
                        block_end_name(b.kind) + " before the end of " + name);
  }
  for (const auto& [kind, count] : skipped_) {
    warn_at(name, 0, 0, kind,
            "skipped " + std::to_string(count) + " " + kind + " primitive(s): not supported yet");
    scene.warning_counts[kind] += uint64_t(count) - 1;  // one warning line, every primitive counted
    scene.skipped[kind] += uint64_t(count);
  }
  warn_if_lit_surfaces_have_no_light(name);
  update_camera(scene.options);
}

void Parser::warn_if_lit_surfaces_have_no_light(const std::string& name) {
  if (!scene.lights.empty()) return;
  uint64_t lit = 0;
  for (const Primitive& prim : scene.primitives) {
    const SurfaceType t = scene.materials[size_t(prim.material)].surface;
    lit += t == SurfaceType::kMatte || t == SurfaceType::kPlastic || t == SurfaceType::kMetal;
  }
  if (lit == 0) return;
  warn_at(name, 0, 0, "no light",
          "no light source reaches the " + std::to_string(lit) +
              " primitive(s) with a lit surface (matte, plastic, metal): they render black; "
              "declare a LightSource (ambientlight, distantlight, pointlight)");
}

int Parser::material_index() {
  Material m = attributes.surface;
  for (int i = 0; i < 3; ++i) m.Cs[i] = attributes.color[i], m.Os[i] = 1;
  auto same = [](const Material& a, const Material& b) {
    for (int i = 0; i < 3; ++i)
      if (a.Cs[i] != b.Cs[i] || a.Os[i] != b.Os[i] || a.specularcolor[i] != b.specularcolor[i])
        return false;
    return a.surface == b.surface && a.Ka == b.Ka && a.Kd == b.Kd && a.Ks == b.Ks &&
           a.roughness == b.roughness;
  };
  for (size_t i = 0; i < scene.materials.size(); ++i)
    if (same(scene.materials[i], m)) return static_cast<int>(i);
  scene.materials.push_back(m);
  return static_cast<int>(scene.materials.size() - 1);
}

glm::dmat4 Parser::object_to_camera() const {
  const double t = scene.options.shutter_open;
  return camera_.at(t) * ctm.at(t);
}

void Parser::add_patch(const Request& r, const BezierPatch<double>& object_patch, float u0,
                       float u1, float v0, float v1, const PrimitiveVariables<double>* vars) {
  if (in_motion()) {
    // This key's geometry; MotionEnd makes the primitives once every key has come.
    MovingGeometry& g = motion_->geometry;
    const size_t key = motion_->geometry_key;
    g.patches[key].push_back(object_patch);
    for (float x : {u0, u1, v0, v1}) g.uv[key].push_back(x);
    if (key == 0) g.variables.push_back(vars ? *vars : PrimitiveVariables<double>());
    return;
  }
  add_primitive(r, {}, {object_patch}, u0, u1, v0, v1, vars);
}

namespace {

// The primitive variables in camera space: N by the inverse transpose of the object-to-camera
// matrix's linear part (a normal stays perpendicular to the surface under any affine map).
PrimitiveVariables<double> camera_variables(const PrimitiveVariables<double>& object,
                                            const glm::dmat4& object_to_camera) {
  PrimitiveVariables<double> out = object;
  if (!(object.mask & kVariableN)) return out;
  const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(object_to_camera)));
  for (int i = 0; i < 16; ++i) {
    const Vec3<double>& n = object.N.p[i];
    const glm::dvec3 c = normal_matrix * glm::dvec3(n.x, n.y, n.z);
    out.N.p[i] = Vec3<double>(c.x, c.y, c.z);
  }
  return out;
}

}  // namespace

void Parser::add_primitive(const Request& r, const std::vector<double>& geometry_times,
                           const std::vector<BezierPatch<double>>& object_keys, float u0, float u1,
                           float v0, float v1, const PrimitiveVariables<double>* vars) {
  // Key times: the union of the camera's, the transform's and the geometry's own.
  const std::vector<double> times =
      union_of_times(union_of_times(camera_.times, ctm.times), geometry_times);
  auto to_camera = [&](double t) {
    const glm::dmat4 m = camera_.at(t) * ctm.at(t);
    const BezierPatch<double> object =
        object_keys.size() > 1 ? patch_at(geometry_times, object_keys, t) : object_keys[0];
    BezierPatch<double> out;
    for (int i = 0; i < 16; ++i) {
      const Vec3<double>& p = object.p[i];
      glm::dvec4 q = m * glm::dvec4(p.x, p.y, p.z, 1.0);
      if (q.w == 0.0)
        fail_at(r, "control point " + std::to_string(i) +
                       " is at infinity in camera space (a projective transform with w = 0); "
                       "not finite as a float");
      if (q.w != 1.0) q /= q.w;  // projective Transform matrices
      out.p[i] = Vec3<double>(q.x, q.y, q.z);
      // The float pipeline must see finite numbers too (an overflow also gives NaN, as inf-inf).
      auto finite_float = [](double x) {
        return std::isfinite(x) && std::fabs(x) <= double(FLT_MAX);
      };
      if (!finite_float(q.x) || !finite_float(q.y) || !finite_float(q.z))
        fail_at(r, "control point " + std::to_string(i) +
                       " is not finite as a float in camera space (an overflowing transform or "
                       "basis, or a projective transform with w = 0)");
    }
    return out;
  };
  Primitive prim;
  const double t0 = times.empty() ? 0.0 : times[0];
  if (times.empty()) {
    prim.patch = to_camera(t0);
  } else {
    prim.motion_times = times;
    for (double t : times) prim.motion_patches.push_back(to_camera(t));
    prim.patch = prim.motion_patches[0];
  }
  const glm::dmat4 m0 = camera_.at(t0) * ctm.at(t0);
  bool negative = glm::determinant(glm::dmat3(m0)) < 0;
  switch (attributes.orientation) {
    case Orientation::kOutside:
      prim.flip_normal = negative;
      break;
    case Orientation::kInside:
      prim.flip_normal = !negative;
      break;
    case Orientation::kLeftHanded:
      prim.flip_normal = false;
      break;
    case Orientation::kRightHanded:
      prim.flip_normal = true;
      break;
  }
  prim.u_range[0] = u0, prim.u_range[1] = u1, prim.v_range[0] = v0, prim.v_range[1] = v1;
  prim.material = material_index();
  prim.sides = attributes.sides;
  prim.source_line = static_cast<uint32_t>(r.line);
  if (attributes.displacement.type != DisplacementType::kNone) {
    prim.displacement = int32_t(scene.displacements.size());
    scene.displacements.push_back(displacement_of_primitive(*this, m0, prim.u_range, prim.v_range));
  }
  if (vars && vars->mask != 0) {
    prim.variables = int32_t(scene.variables.size());
    scene.variables.push_back(camera_variables(*vars, m0));
  }
  scene.primitives.push_back(prim);
}

// --- structure requests -------------------------------------------------------------------

void add_structure_handlers(HandlerTable& t) {
  t["version"] = [](Parser&, const Request&) {};
  t["Declare"] = [](Parser&, const Request& r) {
    ArgReader a(r);
    a.string("name");
    a.string("declaration");
    a.finish();
  };
  t["FrameBegin"] = [](Parser& p, const Request& r) {
    ArgReader a(r);
    if (!a.at_end()) a.number("frame number");
    a.finish();
    if (p.in_world) fail_at(r, "FrameBegin inside WorldBegin/WorldEnd");
    p.push_block(r, BlockKind::kFrame);
  };
  t["FrameEnd"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    p.pop_block(r, BlockKind::kFrame);
  };
  t["WorldBegin"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    if (p.in_world) fail_at(r, "WorldBegin inside another WorldBegin/WorldEnd");
    p.push_block(r, BlockKind::kWorld);
    if (p.world_done) {
      p.ignore_world = true;
      p.warn_once(r, "second world",
                  "only the first WorldBegin/WorldEnd block is read; this one is ignored");
    }
    p.in_world = true;
    p.camera_ = p.ctm;  // the current transform at WorldBegin is world -> camera
    p.ctm = MovingMatrix{};
    const RenderOptions& o = p.scene.options;
    if (o.fstop > 0 && o.projection != Projection::kPerspective)
      fail_at(r,
              "DepthOfField needs Projection \"perspective\" (a thin lens; the projection is "
              "orthographic)");
  };
  t["WorldEnd"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    p.pop_block(r, BlockKind::kWorld);
    p.in_world = false;
    p.world_done = true;
    p.ignore_world = false;
  };
  t["AttributeBegin"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    p.push_block(r, BlockKind::kAttribute);
  };
  t["AttributeEnd"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    p.pop_block(r, BlockKind::kAttribute);
  };
  t["TransformBegin"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    p.push_block(r, BlockKind::kTransform);
  };
  t["TransformEnd"] = [](Parser& p, const Request& r) {
    ArgReader(r).finish();
    p.pop_block(r, BlockKind::kTransform);
  };
  t["ReadArchive"] = [](Parser& p, const Request& r) {
    ArgReader a(r);
    std::string name = a.string("archive file name");
    a.finish();
    p.push_archive(r, name);
  };
}

}  // namespace reyes::rib

namespace reyes {

Scene parse_rib_string(const std::string& text, const std::string& name,
                       const RibParseOptions& options, const std::string& base_dir) {
  Scene scene;
  rib::Parser parser(scene, options);
  parser.run(text, name, base_dir.empty() ? "." : base_dir);
  return scene;
}

Scene parse_rib_file(const std::string& path, const RibParseOptions& options) {
  std::string error;
  std::string text = rib::read_file(path, error);
  if (!error.empty()) throw RibError(path + ": error: " + error, path, 0, 0);
  return parse_rib_string(text, path, options, rib::parent_dir(path));
}

}  // namespace reyes
