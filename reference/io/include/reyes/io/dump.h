// Per-stage dumps (docs/dump-format.md): a directory with info.json and one self-checking
// binary file per stage, in canonical order, so dumps of any backend can be diffed.
#pragma once

#include <stdexcept>
#include <string>

#include "reyes/frame/stage_data.h"

namespace reyes {

// 2: motion keys (P per key in grids.rdump, motion and lens in info.json).
constexpr uint32_t kDumpVersion = 2;

enum class DumpStage : uint32_t { kLeaves = 1, kGrids = 2, kShaded = 3, kSamples = 4 };

struct DumpError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Creates `dir` if needed and writes leaves.rdump, grids.rdump, shaded.rdump, samples.rdump
// and info.json. `scalar_bytes` (4 or 8) is the precision P and N are stored in.
void write_dump(const std::string& dir, const StageData& data, int scalar_bytes);

// Reads and validates (magic, version, stage, sizes, checksum) a dump directory.
StageData read_dump(const std::string& dir);

// FNV-1a 64 of a byte range: the checksum each dump file carries.
uint64_t fnv1a64(const void* data, size_t bytes, uint64_t seed = 0xcbf29ce484222325ull);

}  // namespace reyes
