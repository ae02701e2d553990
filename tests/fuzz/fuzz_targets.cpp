#include "fuzz_targets.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"
#include "reyes/scene/rib_parser.h"

namespace fs = std::filesystem;

namespace reyes::fuzz {

namespace {

// A scratch place private to this process: tmpfs when there is one (the fuzzers write a file
// per execution).
fs::path scratch(const std::string& name) {
  const fs::path base =
      fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  return base / ("reyes-fuzz-" + std::to_string(::getpid()) + "-" + name);
}

void write_file(const fs::path& path, const char* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data, std::streamsize(size));
}

}  // namespace

void parse_rib_bytes(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // A SubdivisionMesh of a few dozen faces at level 8 is millions of patches by design: the
    // fuzzer looks for crashes, not for the memory that costs.
    RibParseOptions options;
    options.max_subdivision_patches = size_t(1) << 16;
    parse_rib_string(text, "fuzz.rib", options, "/nonexistent-reyes-fuzz-dir");
  } catch (const RibError&) {
  }
}

void read_dump_bytes(const uint8_t* data, size_t size) {
  static const char* const kFiles[] = {"info.json", "leaves.rdump", "grids.rdump", "shaded.rdump",
                                       "samples.rdump"};
  // One directory for the process, removed at exit.
  static const struct ScratchDir {
    fs::path path = scratch("dump");
    ~ScratchDir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } scratch_dir;
  const fs::path& dir = scratch_dir.path;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  size_t begin = 0;
  for (const char* name : kFiles) {
    if (begin > bytes.size()) {
      fs::remove(dir / name, ec);  // a missing part is a missing file
      continue;
    }
    size_t end = bytes.find(kDumpFileSeparator, begin);
    if (end == std::string::npos) end = bytes.size();
    write_file(dir / name, bytes.data() + begin, end - begin);
    begin = end + kDumpFileSeparator.size();
  }
  try {
    read_dump(dir.string());
  } catch (const DumpError&) {
  }
}

void read_exr_bytes(const uint8_t* data, size_t size) {
  const fs::path path = scratch("image.exr");
  write_file(path, reinterpret_cast<const char*>(data), size);
  try {
    read_exr(path.string());
  } catch (const ImageError&) {
  }
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace reyes::fuzz
