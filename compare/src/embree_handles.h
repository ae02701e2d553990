// Embree handles owned by unique_ptr: Embree counts references, and each handle gives its one
// back on every way out of a check (an exception from a scene build or a trace included).
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <type_traits>

namespace reyes {

struct EmbreeDeviceRelease {
  void operator()(RTCDevice device) const { rtcReleaseDevice(device); }
};
struct EmbreeSceneRelease {
  void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
};
struct EmbreeGeometryRelease {
  void operator()(RTCGeometry geometry) const { rtcReleaseGeometry(geometry); }
};
using DeviceHandle = std::unique_ptr<std::remove_pointer_t<RTCDevice>, EmbreeDeviceRelease>;
using SceneHandle = std::unique_ptr<std::remove_pointer_t<RTCScene>, EmbreeSceneRelease>;
using GeometryHandle = std::unique_ptr<std::remove_pointer_t<RTCGeometry>, EmbreeGeometryRelease>;

}  // namespace reyes
