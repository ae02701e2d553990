// GPU faults lose the frame cleanly: device memory over the limit (or exhausted) refuses the
// frame with ResourceLimitExceeded and leaves the device usable; a kernel that traps is a
// DeviceFault; through the command line each is its exit status and message with no image
// written. The trap poisons the process's CUDA context, so it runs in a child `reyes`.
// Skips where no CUDA device is present.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "command_fixture.h"
#include "gpu/gpu_test_support.h"
#include "process_helpers.h"
#include "reyes/frame/device_fault.h"
#include "reyes/frame/resource_limits.h"

namespace reyes {
namespace {

using namespace gpu_test;

// The reyes beside this test (the GPU bundle's layout), else the one this build made.
std::string reyes_binary() {
  char self[4096] = {0};
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n > 0) {
    const std::filesystem::path sibling = std::filesystem::path(self).parent_path() / "reyes";
    if (std::filesystem::exists(sibling)) return sibling.string();
  }
  return REYES_BIN;
}

std::string fixture_path(const std::string& name) {
  const char* dir = std::getenv("REYES_FIXTURES_DIR");
  return std::string(dir && *dir ? dir : REYES_FIXTURES_DIR) + "/" + name;
}

class GpuFaultCommand : public test::CommandTest {
 protected:
  // `reyes render` of the teapot on the GPU (320x240, 4 spp) into output(), with `extra`
  // options; its exit status.
  int render_teapot(const std::string& extra) {
    const std::string cmd = reyes_binary() + " render " + fixture_path("teapot.rib") +
                            " -q --backend gpu --resolution 320x240 --spp 4 " + extra + " -o " +
                            output() + " > " + path("out.txt") + " 2> " + path("err.txt");
    return test::run_command(cmd);
  }
  std::string output() const { return path("frame.exr"); }
};

TEST(GpuFaults, DeviceMemoryLimitRefusesTheFrameAndTheDeviceStaysUsable) {
  REYES_REQUIRE_GPU();
  const Scene scene = fixture("teapot.rib", "320x240", 4);
  RenderSettings s = settings_with(Rasterizer::kBoundingBox, false);
  const FrameOutput before = gpu_render(scene, s, GpuSchedule::kMegakernel);
  // 1 MiB holds neither the pools nor the 320x240x4 sample buffer (9.2 MB): refused before the
  // scene is uploaded.
  s.gpu.max_device_memory = 1u << 20;
  try {
    gpu_render(scene, s, GpuSchedule::kMegakernel);
    ADD_FAILURE() << "a frame over --gpu-max-memory rendered";
  } catch (const ResourceLimitExceeded& e) {
    EXPECT_NE(std::strstr(e.what(), "GPU out of memory"), nullptr) << e.what();
    EXPECT_NE(std::strstr(e.what(), "sample buffer"), nullptr) << e.what();
    EXPECT_NE(std::strstr(e.what(), "--gpu-max-memory"), nullptr) << e.what();
  }
  // A limit the sample buffer fits but the queues and grid pools do not: refused before the
  // upload too (the budget counts the pools at their capacities).
  s.gpu.max_device_memory = 11u << 20;
  try {
    gpu_render(scene, s, GpuSchedule::kMegakernel);
    ADD_FAILURE() << "a frame over --gpu-max-memory rendered";
  } catch (const ResourceLimitExceeded& e) {
    EXPECT_NE(std::strstr(e.what(), "GPU out of memory"), nullptr) << e.what();
  }
  // The device is still usable: the same frame without the limit is the same image.
  s.gpu.max_device_memory = 0;
  const FrameOutput after = gpu_render(scene, s, GpuSchedule::kMegakernel);
  ASSERT_EQ(after.image.data.size(), before.image.data.size());
  EXPECT_EQ(
      std::memcmp(after.image.data.data(), before.image.data.data(), before.image.data.size() * 4),
      0);
}

TEST_F(GpuFaultCommand, OutOfDeviceMemoryExits71AndWritesNothing) {
  REYES_REQUIRE_GPU();
  EXPECT_EQ(render_teapot("--gpu-max-memory 1M"), 71) << err();
  EXPECT_NE(err().find("GPU out of memory"), std::string::npos) << err();
  EXPECT_FALSE(std::filesystem::exists(output()));
}

TEST_F(GpuFaultCommand, KernelTrapExits70AndWritesNothing) {
  REYES_REQUIRE_GPU();
  EXPECT_EQ(render_teapot("--gpu-inject-fault trap"), 70) << err();
  EXPECT_NE(err().find("GPU fault"), std::string::npos) << err();
  EXPECT_NE(err().find("nothing was written"), std::string::npos) << err();
  EXPECT_FALSE(std::filesystem::exists(output()));
  // Without the trap the same command renders.
  EXPECT_EQ(render_teapot(""), 0) << err();
  EXPECT_TRUE(std::filesystem::exists(output()));
}

}  // namespace
}  // namespace reyes
