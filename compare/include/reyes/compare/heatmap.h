// False-colour pictures of image differences for people: an error map through a perceptual
// colour ramp (matplotlib's "inferno": black -> purple -> orange -> pale yellow, monotonic in
// lightness) and the "diff x16" image of the verify report (|test - reference| * 16, sRGB).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "reyes/frame/image.h"

namespace reyes {

// Colour for a non-finite error (NaN / Inf), outside the ramp's hues so it stands out.
constexpr std::array<unsigned char, 3> kHeatmapNonFiniteColor = {0, 255, 0};

// The ramp at t in [0, 1] (clamped; NaN gives kHeatmapNonFiniteColor).
std::array<unsigned char, 3> inferno_color(float t);

// The scale the heatmap of `errors` uses by default: the largest finite error, but at least
// `floor_value` (pass the fail threshold, so errors below it stay dark) and never 0.
float heatmap_scale(const std::vector<float>& errors, float floor_value);

// Interleaved RGB bytes (width*height*3): error 0 -> ramp(0), error >= max_value -> ramp(1),
// linear in between; non-finite errors -> kHeatmapNonFiniteColor.
std::vector<unsigned char> error_heatmap_rgb(const std::vector<float>& errors, int width,
                                             int height, float max_value);

// The legend for the summary text, e.g. "heatmap (inferno): black = 0 ... pale yellow >= 0.004;
// green = NaN/Inf".
std::string heatmap_legend(float max_value);

// "diff x16": |test - reference| * gain per R G B (a missing colour channel is 0; a single
// compared channel shows as grey), clamped to [0,1] and sRGB-encoded; NaN/Inf -> magenta.
std::vector<unsigned char> diff_x16_rgb(const Image& test, const Image& reference,
                                        float gain = 16.0f);

}  // namespace reyes
