// Renders a fixture (fixtures/<name>.rib) on the CPU with the command line's overrides, keeping
// every stage's records: what the oracle, dump and differ tests start from.
#pragma once

#include <cstdint>
#include <string>

#include "render_cli.h"
#include "reyes/cpu/cpu_renderer.h"

namespace reyes::test {

inline FrameOutput render_fixture(const std::string& name, const std::string& resolution, int spp,
                                  uint32_t seed = 0, const std::string& precision = "float") {
  RenderCliOptions o;
  o.resolution = resolution;
  o.spp = spp;
  o.seed = seed;
  o.precision = precision;
  o.quiet = true;
  const Scene scene = load_scene(std::string(REYES_FIXTURES_DIR) + "/" + name + ".rib", o);
  RenderSettings s = render_settings_for(o, Backend::kCpu);
  s.keep_stage_data = true;
  return render_cpu(scene, s);
}

}  // namespace reyes::test
