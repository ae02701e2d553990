#include "output_paths.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "reyes/compare/exit_codes.h"

namespace fs = std::filesystem;

namespace reyes {

namespace {

const char* expected_extensions(OutputKind kind) {
  switch (kind) {
    case OutputKind::kExr:
      return ".exr";
    case OutputKind::kPng:
      return ".png";
    case OutputKind::kImage:
      return ".exr (OpenEXR, float RGBA+Z) or .png (8-bit sRGB RGBA preview)";
    default:
      return "";
  }
}

bool extension_supported(const std::string& path, OutputKind kind) {
  switch (kind) {
    case OutputKind::kExr:
      return has_extension(path, ".exr");
    case OutputKind::kPng:
      return has_extension(path, ".png");
    case OutputKind::kImage:
      return has_extension(path, ".exr") || has_extension(path, ".png");
    default:
      return true;
  }
}

// Creates `dir` (and its parents) and checks it is a writable directory; "" when fine.
std::string writable_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return "cannot create directory '" + dir.string() + "': " + ec.message();
  if (!fs::is_directory(dir, ec)) return "'" + dir.string() + "' is not a directory";
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    return "directory '" + dir.string() + "' is not writable: " + std::strerror(errno);
  return {};
}

}  // namespace

bool has_extension(const std::string& path, const char* extension) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext == extension;
}

int prepare_outputs(const char* command, const std::vector<OutputSpec>& outputs) {
  for (const OutputSpec& o : outputs) {
    if (o.path.empty() || (o.kind == OutputKind::kJson && o.path == "-")) continue;
    if (!extension_supported(o.path, o.kind)) {
      std::cerr << "reyes " << command << ": " << o.option << " '" << o.path
                << "': unsupported output format; use " << expected_extensions(o.kind) << "\n";
      return kExitUsage;
    }
    std::string problem;
    if (o.kind == OutputKind::kDirectory) {
      problem = writable_directory(o.path);
    } else {
      std::error_code ec;
      if (fs::is_directory(o.path, ec)) {
        problem = "'" + o.path + "' is a directory";
      } else {
        const fs::path parent = fs::path(o.path).parent_path();
        problem = writable_directory(parent.empty() ? fs::path(".") : parent);
      }
    }
    if (!problem.empty()) {
      std::cerr << "reyes " << command << ": " << o.option << " '" << o.path
                << "': cannot write: " << problem << "\n";
      return kExitCannotWrite;
    }
  }
  return kExitOk;
}

}  // namespace reyes
