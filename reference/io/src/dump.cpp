// Writing and reading per-stage dumps. Layout documented in docs/dump-format.md.
#include "reyes/io/dump.h"

#include <cfloat>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <type_traits>
#include <vector>

#include "dump_validate.h"

namespace reyes {

static_assert(sizeof(LeafRecord) == 40, "dump layout: LeafRecord is 40 bytes");
static_assert(sizeof(GridHeader) == 20, "dump layout: GridHeader is 20 bytes");
static_assert(sizeof(SampleDumpRecord) == 32, "dump layout: SampleDumpRecord is 32 bytes");

namespace {

constexpr char kMagic[8] = {'R', 'E', 'Y', 'E', 'S', 'D', 'M', 'P'};

struct FileHeader {
  char magic[8];
  uint32_t version;
  uint32_t stage;
  uint32_t scalar_bytes;
  uint32_t reserved;
  uint64_t record_count;
  uint64_t payload_bytes;
  uint64_t checksum;
  uint64_t padding[2];
};
static_assert(sizeof(FileHeader) == 64, "dump header is 64 bytes");

const char* stage_file(DumpStage s) {
  switch (s) {
    case DumpStage::kLeaves:
      return "leaves.rdump";
    case DumpStage::kGrids:
      return "grids.rdump";
    case DumpStage::kShaded:
      return "shaded.rdump";
    default:
      return "samples.rdump";
  }
}

class Payload {
 public:
  template <typename V>
  void put(const V& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(V));
  }
  const std::vector<char>& bytes() const { return bytes_; }
  void reserve(size_t n) { bytes_.reserve(n); }

 private:
  std::vector<char> bytes_;
};

void write_stage(const std::filesystem::path& dir, DumpStage stage, uint32_t scalar_bytes,
                 uint64_t records, const void* bytes, size_t size, nlohmann::json& files) {
  FileHeader h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kDumpVersion;
  h.stage = uint32_t(stage);
  h.scalar_bytes = scalar_bytes;
  h.record_count = records;
  h.payload_bytes = size;
  h.checksum = fnv1a64(bytes, size);
  const std::filesystem::path path = dir / stage_file(stage);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw DumpError(tmp.string() + ": cannot open for writing");
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write(static_cast<const char*>(bytes), std::streamsize(size));
    if (!out) throw DumpError(tmp.string() + ": write failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
  files[stage_file(stage)] = {
      {"records", records}, {"payload_bytes", h.payload_bytes}, {"checksum", h.checksum}};
}

template <typename S>
void put_vertex(Payload& p, const StageData& d, size_t v) {
  for (int c = 0; c < 3; ++c) p.put(S(d.P[v * 3 + c]));
  for (int c = 0; c < 3; ++c) p.put(S(d.N[v * 3 + c]));
  p.put(d.u[v]);
  p.put(d.v[v]);
}

size_t vertex_count(const GridHeader& g) {
  return size_t(g.nu + 1) * size_t(g.nv + 1);
}

nlohmann::json info_json(const FrameInfo& i) {
  nlohmann::json j;
  j["backend"] = i.backend;
  j["precision"] = i.precision;
  j["arithmetic"] = i.arithmetic;
  j["scene"] = i.scene;
  j["width"] = i.width;
  j["height"] = i.height;
  j["sampler"] = {{"strata_x", i.sampler.strata_x},
                  {"strata_y", i.sampler.strata_y},
                  {"seed", i.sampler.seed},
                  {"jitter", i.sampler.jitter},
                  {"time_lens", int(i.sampler.time_lens)},
                  {"repeat_tile", i.sampler.repeat_tile}};
  j["rasterizer"] = i.rasterizer == Rasterizer::kNearest ? "nearest" : "bbox";
  const CameraT<double>& c = i.camera;
  j["camera"] = {
      {"xres", c.xres},
      {"yres", c.yres},
      {"projection", c.projection == Projection::kPerspective ? "perspective" : "orthographic"},
      {"inv_tan_half_fov", c.inv_tan_half_fov},
      {"screen", {c.screen_left, c.screen_right, c.screen_bottom, c.screen_top}},
      {"near", c.near_clip},
      {"far", c.far_clip},
      {"lens_radius", c.lens_radius},
      {"focal_distance", c.focal_distance}};
  std::vector<float> times(i.motion.time, i.motion.time + i.motion.count);
  j["motion"] = {
      {"keys", i.motion.count}, {"times", times}, {"shutter", {i.shutter_open, i.shutter_close}}};
  j["shading_rate"] = i.shading_rate;
  j["grid_size"] = i.grid_size;
  j["eye_split_limit"] = i.eye_split_limit;
  j["dicing"] = i.crack_free_dicing ? "watertight" : "per-leaf";
  j["displacement"] = i.displacement ? "on" : "off";
  return j;
}

// An integer field of info.json, in the range of T. A float or out-of-range value is
// corruption, and converting it would be undefined behaviour (found by fuzz_dump).
template <typename T>
T json_integer(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u <= uint64_t(std::numeric_limits<T>::max())) return T(u);
  } else if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    if (std::is_signed<T>::value && i >= int64_t(std::numeric_limits<T>::min())) return T(i);
  }
  throw DumpError(std::string("\"") + key + "\" is not an integer in range: " + v.dump());
}

FrameInfo info_from_json(const nlohmann::json& j) {
  FrameInfo i;
  i.backend = j.at("backend").get<std::string>();
  i.precision = j.at("precision").get<std::string>();
  // Dumps written before the field have no "arithmetic".
  const auto arithmetic = j.find("arithmetic");
  if (arithmetic != j.end()) {
    if (!arithmetic->is_string() ||
        (*arithmetic != "strict" && *arithmetic != "contracted" && *arithmetic != "unknown"))
      throw DumpError("\"arithmetic\" is not \"strict\" or \"contracted\": " + arithmetic->dump());
    i.arithmetic = arithmetic->get<std::string>();
  }
  i.scene = j.at("scene").get<std::string>();
  i.width = json_integer<int>(j, "width");
  i.height = json_integer<int>(j, "height");
  const auto& s = j.at("sampler");
  i.sampler.strata_x = json_integer<int>(s, "strata_x");
  i.sampler.strata_y = json_integer<int>(s, "strata_y");
  i.sampler.seed = json_integer<uint32_t>(s, "seed");
  i.sampler.jitter = s.at("jitter").get<bool>();
  i.sampler.time_lens = TimeLensStrategy(json_integer<int>(s, "time_lens"));
  i.sampler.repeat_tile = json_integer<int>(s, "repeat_tile");
  i.rasterizer = j.at("rasterizer").get<std::string>() == "nearest" ? Rasterizer::kNearest
                                                                    : Rasterizer::kBoundingBox;
  const auto& c = j.at("camera");
  i.camera.xres = json_integer<int>(c, "xres");
  i.camera.yres = json_integer<int>(c, "yres");
  i.camera.projection = c.at("projection").get<std::string>() == "perspective"
                            ? Projection::kPerspective
                            : Projection::kOrthographic;
  i.camera.inv_tan_half_fov = c.at("inv_tan_half_fov").get<double>();
  auto sw = c.at("screen");
  i.camera.screen_left = sw.at(0).get<double>();
  i.camera.screen_right = sw.at(1).get<double>();
  i.camera.screen_bottom = sw.at(2).get<double>();
  i.camera.screen_top = sw.at(3).get<double>();
  i.camera.near_clip = c.at("near").get<double>();
  i.camera.far_clip = c.at("far").get<double>();
  i.camera.lens_radius = c.at("lens_radius").get<double>();
  i.camera.focal_distance = c.at("focal_distance").get<double>();
  const auto& m = j.at("motion");
  i.motion.count = m.at("keys").get<int>();
  if (i.motion.count < 1 || i.motion.count > kMaxMotionKeys)
    throw DumpError("motion keys " + std::to_string(i.motion.count) + " out of range");
  const auto times = m.at("times").get<std::vector<float>>();
  if (times.size() != size_t(i.motion.count))
    throw DumpError("motion times do not match the key count");
  for (int k = 0; k < kMaxMotionKeys; ++k)
    i.motion.time[k] = times[size_t(k < i.motion.count ? k : i.motion.count - 1)];
  i.shutter_open = m.at("shutter").at(0).get<double>();
  i.shutter_close = m.at("shutter").at(1).get<double>();
  const double rate = j.at("shading_rate").get<double>();
  if (!(rate > 0 && rate <= double(FLT_MAX)))
    throw DumpError("\"shading_rate\" is not a positive float: " + j.at("shading_rate").dump());
  i.shading_rate = float(rate);
  i.grid_size = json_integer<int>(j, "grid_size");
  i.eye_split_limit = json_integer<int>(j, "eye_split_limit");
  // Dumps written before crack-free dicing have no "dicing": they diced each leaf alone.
  const auto dicing = j.find("dicing");
  if (dicing != j.end()) {
    if (!dicing->is_string() || (*dicing != "watertight" && *dicing != "per-leaf"))
      throw DumpError("\"dicing\" is not \"watertight\" or \"per-leaf\": " + dicing->dump());
    i.crack_free_dicing = *dicing == "watertight";
  } else {
    i.crack_free_dicing = false;
  }
  // Dumps written before displacement have no "displacement" (and no Displacement to apply).
  const auto disp = j.find("displacement");
  if (disp != j.end()) {
    if (!disp->is_string() || (*disp != "on" && *disp != "off"))
      throw DumpError("\"displacement\" is not \"on\" or \"off\": " + disp->dump());
    i.displacement = *disp == "on";
  }
  return i;
}

struct StageFile {
  FileHeader header;
  std::vector<char> payload;
};

// Reads and validates one stage file. With `into` set, a payload of exactly `into_bytes` is read
// straight into it (the sample buffer is large: no second copy) and StageFile::payload stays
// empty.
StageFile read_stage(const std::filesystem::path& dir, DumpStage stage, void* into = nullptr,
                     uint64_t into_bytes = 0) {
  const std::filesystem::path path = dir / stage_file(stage);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DumpError(path.string() + ": missing or unreadable dump file");
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) throw DumpError(path.string() + ": not a regular file");
  StageFile f{};
  in.read(reinterpret_cast<char*>(&f.header), sizeof f.header);
  if (in.gcount() != std::streamsize(sizeof f.header))
    throw DumpError(path.string() + ": truncated (shorter than the 64-byte header)");
  if (std::memcmp(f.header.magic, kMagic, 8) != 0)
    throw DumpError(path.string() + ": not a reyes dump (bad magic)");
  if (f.header.reserved != 0 || f.header.padding[0] != 0 || f.header.padding[1] != 0)
    throw DumpError(path.string() + ": reserved header bytes are not zero (corrupted)");
  if (f.header.version != kDumpVersion)
    throw DumpError(path.string() + ": dump version " + std::to_string(f.header.version) +
                    ", this build reads version " + std::to_string(kDumpVersion));
  if (f.header.stage != uint32_t(stage))
    throw DumpError(path.string() + ": holds stage " + std::to_string(f.header.stage) +
                    ", expected " + std::to_string(uint32_t(stage)));
  if (f.header.scalar_bytes != 4 && f.header.scalar_bytes != 8)
    throw DumpError(path.string() + ": bad scalar size " + std::to_string(f.header.scalar_bytes));
  // Before allocating: the payload must be what is left of the file.
  if (f.header.payload_bytes != file_bytes - sizeof f.header)
    throw DumpError(path.string() + ": truncated or padded (header promises " +
                    std::to_string(f.header.payload_bytes) + " payload bytes, file has " +
                    std::to_string(file_bytes - sizeof f.header) + ")");
  if (into && f.header.payload_bytes != into_bytes)
    throw DumpError(path.string() + ": payload of " + std::to_string(f.header.payload_bytes) +
                    " bytes, expected " + std::to_string(into_bytes) +
                    " for the records info.json describes");
  char* dest = static_cast<char*>(into);
  if (!into) {
    f.payload.resize(f.header.payload_bytes);
    dest = f.payload.data();
  }
  in.read(dest, std::streamsize(f.header.payload_bytes));
  if (uint64_t(in.gcount()) != f.header.payload_bytes)
    throw DumpError(path.string() + ": truncated (header promises " +
                    std::to_string(f.header.payload_bytes) + " payload bytes, file has " +
                    std::to_string(in.gcount()) + ")");
  if (fnv1a64(dest, f.header.payload_bytes) != f.header.checksum)
    throw DumpError(path.string() + ": checksum mismatch (corrupted)");
  // The checksum covers the payload only: what lies around it must be as the format says.
  if (in.peek() != std::char_traits<char>::eof())
    throw DumpError(path.string() + ": trailing bytes after the " +
                    std::to_string(f.header.payload_bytes) + "-byte payload the header promises");
  if (f.header.reserved != 0 || f.header.padding[0] != 0 || f.header.padding[1] != 0)
    throw DumpError(path.string() + ": reserved header fields are not zero");
  return f;
}

// A dump is complete only as info.json describes it: each file must be the one written with
// it (a file from another, interrupted or concurrent dump has another checksum or size).
void check_against_info(const std::filesystem::path& dir, DumpStage stage, const FileHeader& h,
                        const nlohmann::json& files, uint32_t scalar_bytes) {
  const std::string name = stage_file(stage);
  const std::string where = (dir / name).string();
  if (!files.is_object() || !files.contains(name))
    throw DumpError(where + ": not listed in info.json (incomplete dump)");
  const nlohmann::json& f = files.at(name);
  if (json_integer<uint64_t>(f, "records") != h.record_count ||
      json_integer<uint64_t>(f, "payload_bytes") != h.payload_bytes ||
      json_integer<uint64_t>(f, "checksum") != h.checksum)
    throw DumpError(where + ": does not match info.json (a file of another or unfinished dump)");
  if (h.scalar_bytes != scalar_bytes)
    throw DumpError(where + ": scalar size differs from the other dump files");
}

// FNV-1a of info.json's content without its own checksum: a corrupted value is detected.
uint64_t info_checksum(nlohmann::json info) {
  info.erase("info_checksum");
  const std::string text = info.dump();
  return fnv1a64(text.data(), text.size());
}

class Reader {
 public:
  Reader(const StageFile& f, std::string name) : f_(f), name_(std::move(name)) {}
  template <typename V>
  V get() {
    V v;
    need(sizeof(V));
    std::memcpy(&v, f_.payload.data() + pos_, sizeof(V));
    pos_ += sizeof(V);
    return v;
  }
  void need(size_t n) const {
    if (pos_ + n > f_.payload.size())
      throw DumpError(name_ + ": records run past the payload (inconsistent counts)");
  }
  bool done() const { return pos_ == f_.payload.size(); }

 private:
  const StageFile& f_;
  std::string name_;
  size_t pos_ = 0;
};

}  // namespace

uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

void write_dump(const std::string& dir_name, const StageData& d, int scalar_bytes) {
  if (scalar_bytes != 4 && scalar_bytes != 8) throw DumpError("scalar_bytes must be 4 or 8");
  const std::filesystem::path dir(dir_name);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw DumpError(dir_name + ": cannot create dump directory: " + ec.message());
  // info.json goes first and comes back last: a dump interrupted (killed, disk full) in
  // between has none, and never reads as complete, not even as the dump it replaces.
  std::filesystem::remove(dir / "info.json", ec);
  if (ec) throw DumpError(dir_name + "/info.json: cannot remove the previous one: " + ec.message());
  nlohmann::json files = nlohmann::json::object();

  write_stage(dir, DumpStage::kLeaves, uint32_t(scalar_bytes), d.leaves.size(), d.leaves.data(),
              d.leaves.size() * sizeof(LeafRecord), files);

  Payload grids;
  const size_t vertices = d.P.size() / 3;
  const int slots = d.info.motion_slots();
  if (d.P_later.size() != size_t(slots - 1) * vertices * 3)
    throw DumpError("stage data holds P for " + std::to_string(d.P_later.size() / 3) +
                    " later-key vertices, expected " + std::to_string(slots - 1) + " x " +
                    std::to_string(vertices));
  for (const GridHeader& g : d.grids) {
    grids.put(g);
    for (size_t k = 0; k < vertex_count(g); ++k) {
      if (scalar_bytes == 4)
        put_vertex<float>(grids, d, g.vertex_offset + k);
      else
        put_vertex<double>(grids, d, g.vertex_offset + k);
    }
    // Then P at each later motion key.
    for (int key = 1; key < slots; ++key)
      for (size_t k = 0; k < vertex_count(g); ++k)
        for (int c = 0; c < 3; ++c) {
          const double v = d.P_later[(size_t(key - 1) * vertices + g.vertex_offset + k) * 3 + c];
          if (scalar_bytes == 4)
            grids.put(float(v));
          else
            grids.put(v);
        }
  }
  write_stage(dir, DumpStage::kGrids, uint32_t(scalar_bytes), d.grids.size(), grids.bytes().data(),
              grids.bytes().size(), files);

  Payload shaded;
  for (size_t gi = 0; gi < d.grids.size(); ++gi) {
    const GridHeader& g = d.grids[gi];
    shaded.put(uint32_t(gi));
    shaded.put(uint32_t(vertex_count(g)));
    for (size_t k = 0; k < vertex_count(g); ++k) {
      const size_t v = g.vertex_offset + k;
      for (int c = 0; c < 3; ++c) shaded.put(d.Ci[v * 3 + c]);
      for (int c = 0; c < 3; ++c) shaded.put(d.Oi[v * 3 + c]);
    }
  }
  write_stage(dir, DumpStage::kShaded, uint32_t(scalar_bytes), d.grids.size(),
              shaded.bytes().data(), shaded.bytes().size(), files);

  write_stage(dir, DumpStage::kSamples, uint32_t(scalar_bytes), d.samples.size(), d.samples.data(),
              d.samples.size() * sizeof(SampleDumpRecord), files);

  nlohmann::json info = info_json(d.info);
  info["format"] = "reyes-dump";
  info["version"] = kDumpVersion;
  info["files"] = files;
  info["info_checksum"] = info_checksum(info);
  const std::filesystem::path tmp = dir / "info.json.tmp";
  {
    std::ofstream out(tmp);
    out << info.dump(2) << "\n";
    if (!out) throw DumpError(dir_name + "/info.json: write failed (disk full?)");
  }
  std::filesystem::rename(tmp, dir / "info.json");
}

StageData read_dump(const std::string& dir_name) {
  const std::filesystem::path dir(dir_name);
  StageData d;
  nlohmann::json files;
  uint32_t scalar_bytes = 0;
  {
    std::ifstream in(dir / "info.json");
    if (!in)
      throw DumpError(dir_name +
                      ": not a complete dump (no info.json: not a dump directory, or the render "
                      "that wrote it did not finish)");
    nlohmann::json j;
    try {
      in >> j;
      if (!j.is_object() || j.value("format", "") != "reyes-dump")
        throw DumpError("format is not reyes-dump");
      if (json_integer<uint32_t>(j, "version") != kDumpVersion)
        throw DumpError("dump version " + j.at("version").dump() + ", this build reads version " +
                        std::to_string(kDumpVersion));
      if (json_integer<uint64_t>(j, "info_checksum") != info_checksum(j))
        throw DumpError("checksum mismatch (corrupted or edited)");
      d.info = info_from_json(j);
      files = j.at("files");
    } catch (const std::exception& e) {
      throw DumpError(dir_name + "/info.json: " + e.what());
    }
    const std::string precision = d.info.precision;
    if (precision != "float" && precision != "double")
      throw DumpError(dir_name + "/info.json: precision \"" + precision +
                      "\" is not float or double");
    scalar_bytes = precision == "double" ? 8 : 4;
    if (d.info.width <= 0 || d.info.height <= 0 || d.info.sampler.strata_x <= 0 ||
        d.info.sampler.strata_y <= 0)
      throw DumpError(dir_name + "/info.json: resolution or strata not positive");
  }
  StageFile lf = read_stage(dir, DumpStage::kLeaves);
  check_against_info(dir, DumpStage::kLeaves, lf.header, files, scalar_bytes);
  if (lf.header.payload_bytes % sizeof(LeafRecord) != 0 ||
      lf.header.record_count != lf.header.payload_bytes / sizeof(LeafRecord))
    throw DumpError(dir_name + "/leaves.rdump: size does not match its record count");
  d.leaves.resize(lf.header.record_count);
  // memcpy from an empty vector's null data() is undefined even for 0 bytes (fuzz_dump).
  if (!lf.payload.empty()) std::memcpy(d.leaves.data(), lf.payload.data(), lf.payload.size());

  StageFile gf = read_stage(dir, DumpStage::kGrids);
  check_against_info(dir, DumpStage::kGrids, gf.header, files, scalar_bytes);
  const uint32_t sb = gf.header.scalar_bytes;
  Reader gr(gf, dir_name + "/grids.rdump");
  const size_t approx_vertices = gf.payload.size() / (6 * sb + 8);
  d.P.reserve(approx_vertices * 3);
  d.N.reserve(approx_vertices * 3);
  d.u.reserve(approx_vertices);
  d.v.reserve(approx_vertices);
  const int slots = d.info.motion_slots();
  std::vector<std::vector<double>> later(size_t(slots - 1));  // per later key, 3 per vertex
  uint32_t offset = 0;
  for (uint64_t gi = 0; gi < gf.header.record_count; ++gi) {
    GridHeader g = gr.get<GridHeader>();
    if (g.leaf_index >= d.leaves.size())
      throw DumpError(dir_name + "/grids.rdump: grid " + std::to_string(gi) +
                      " names a leaf that does not exist");
    g.vertex_offset = offset;
    for (size_t k = 0; k < vertex_count(g); ++k) {
      for (int c = 0; c < 6; ++c) {
        double v = sb == 4 ? double(gr.get<float>()) : gr.get<double>();
        (c < 3 ? d.P : d.N).push_back(v);
      }
      d.u.push_back(gr.get<float>());
      d.v.push_back(gr.get<float>());
    }
    for (int key = 1; key < slots; ++key)
      for (size_t k = 0; k < vertex_count(g) * 3; ++k)
        later[size_t(key - 1)].push_back(sb == 4 ? double(gr.get<float>()) : gr.get<double>());
    offset += uint32_t(vertex_count(g));
    d.grids.push_back(g);
  }
  for (const std::vector<double>& key : later)
    d.P_later.insert(d.P_later.end(), key.begin(), key.end());
  if (!gr.done()) throw DumpError(dir_name + "/grids.rdump: trailing bytes after the last grid");

  StageFile sf = read_stage(dir, DumpStage::kShaded);
  check_against_info(dir, DumpStage::kShaded, sf.header, files, scalar_bytes);
  Reader sr(sf, dir_name + "/shaded.rdump");
  if (sf.header.record_count != d.grids.size())
    throw DumpError(dir_name + "/shaded.rdump: grid count differs from grids.rdump");
  for (uint64_t gi = 0; gi < sf.header.record_count; ++gi) {
    uint32_t index = sr.get<uint32_t>(), count = sr.get<uint32_t>();
    if (index != gi || count != vertex_count(d.grids[gi]))
      throw DumpError(dir_name + "/shaded.rdump: grid " + std::to_string(gi) +
                      " does not match grids.rdump");
    for (uint32_t k = 0; k < count; ++k) {
      for (int c = 0; c < 3; ++c) d.Ci.push_back(sr.get<float>());
      for (int c = 0; c < 3; ++c) d.Oi.push_back(sr.get<float>());
    }
  }
  if (!sr.done()) throw DumpError(dir_name + "/shaded.rdump: trailing bytes");

  // The sample buffer is the big one: its size is checked against the file before it is
  // allocated (a foreign info.json must not make the reader allocate terabytes).
  const uint64_t expected = uint64_t(d.info.width) * uint64_t(d.info.height) *
                            uint64_t(d.info.sampler.strata_x) * uint64_t(d.info.sampler.strata_y);
  const std::filesystem::path samples_path = dir / stage_file(DumpStage::kSamples);
  std::error_code ec;
  const uint64_t samples_file = std::filesystem::file_size(samples_path, ec);
  if (ec || expected > (UINT64_MAX - sizeof(FileHeader)) / sizeof(SampleDumpRecord) ||
      samples_file != sizeof(FileHeader) + expected * sizeof(SampleDumpRecord))
    throw DumpError(samples_path.string() + ": " +
                    (ec ? "missing or unreadable dump file"
                        : "size does not match the " + std::to_string(expected) +
                              " samples info.json describes (truncated or foreign)"));
  d.samples.resize(expected);
  const StageFile samples =
      read_stage(dir, DumpStage::kSamples, d.samples.data(), expected * sizeof(SampleDumpRecord));
  check_against_info(dir, DumpStage::kSamples, samples.header, files, scalar_bytes);
  if (samples.header.record_count != expected)
    throw DumpError(samples_path.string() + ": record count differs from info.json's samples");
  dump_detail::validate_records(d, dir_name);
  return d;
}

}  // namespace reyes
