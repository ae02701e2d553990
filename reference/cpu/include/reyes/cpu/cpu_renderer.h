// The CPU reference renderer: Bound/Split, Dice, Shade, Sample, Filter on oneTBB.
// Output is bit-identical for any thread count.
#pragma once

#include "reyes/frame/frame_output.h"
#include "reyes/frame/render_settings.h"
#include "reyes/scene/scene.h"

namespace reyes {

FrameOutput render_cpu(const Scene& scene, const RenderSettings& settings);

}  // namespace reyes
