// libFuzzer entry point: see fuzz_targets.h and docs/reliability.md.
#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  reyes::fuzz::read_exr_bytes(data, size);
  return 0;
}
