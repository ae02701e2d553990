// A device failure during a frame: a failed kernel launch, an illegal address, a trap, a lost
// device. The frame is lost: the renderer returns nothing of it, so no command writes a
// partial image. A sticky CUDA error leaves the device unusable for the rest of the process.
// (Device memory that runs out is a ResourceLimitExceeded, reyes/frame/resource_limits.h: the
// frame can be retried at a smaller size.)
#pragma once

#include <stdexcept>

namespace reyes {

struct DeviceFault : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace reyes
