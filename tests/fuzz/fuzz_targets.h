// What the fuzzers exercise, as plain functions: the libFuzzer executables (REYES_FUZZ=ON,
// clang) call them with mutated bytes, and the unit suite calls them with every input kept
// under tests/fuzz/regressions/, so each finding stays fixed. A documented error (RibError,
// DumpError, ImageError) is the expected answer to bad bytes; anything else that escapes (a
// crash, a sanitizer report, std::bad_alloc, std::length_error) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace reyes::fuzz {

// The RIB tokenizer and parser (parse_rib_string), archives resolved against a directory
// that does not exist.
void parse_rib_bytes(const uint8_t* data, size_t size);

// The dump reader (read_dump) on a directory unpacked from `data`: info.json, then the stage
// files in DumpStage order, separated by kDumpFileSeparator (missing parts: missing files).
void read_dump_bytes(const uint8_t* data, size_t size);
inline const std::string kDumpFileSeparator = "\n@@reyes-fuzz-file@@\n";

// The EXR reader of `reyes diff` (read_exr) on `data` written to a file.
void read_exr_bytes(const uint8_t* data, size_t size);

}  // namespace reyes::fuzz
