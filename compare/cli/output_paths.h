// One rule for every command's outputs, checked before any rendering or comparing: the file
// extension names a format this output can write (else exit 64), parent directories are
// created, and the place is writable (else exit 73). So a frame is never lost to a typo in a
// path found only after the render.
#pragma once

#include <string>
#include <vector>

namespace reyes {

enum class OutputKind {
  kExr,        // an OpenEXR file: .exr
  kPng,        // a PNG file: .png
  kImage,      // .exr or .png: the format follows the extension
  kJson,       // any name; "-" is standard output
  kDirectory,  // created if missing
};

struct OutputSpec {
  std::string path;    // empty: not asked for
  const char* option;  // "-o", "--json", ... for messages
  OutputKind kind;
};

// True for a path ending in `extension` (".exr"), in any case.
bool has_extension(const std::string& path, const char* extension);

// Checks every requested output; on the first problem prints "reyes COMMAND: ..." and returns
// kExitUsage (unsupported extension) or kExitCannotWrite; kExitOk when all are fine.
int prepare_outputs(const char* command, const std::vector<OutputSpec>& outputs);

}  // namespace reyes
