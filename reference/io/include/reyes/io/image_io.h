// OpenEXR input and output of an Image, and 8-bit PNG previews.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "reyes/frame/image.h"

namespace reyes {

// A file that cannot be read or written, or is not what was expected.
struct ImageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class ExrPixelType { kHalf, kFloat };

// Writes to a temporary file beside `path` and renames it over `path`, so a failed write never
// leaves a partial image or destroys an existing one. Z and the extra channels are always
// written as float; R G B A use `pixel_type`.
void write_exr(const std::string& path, const Image& image,
               ExrPixelType pixel_type = ExrPixelType::kFloat);
// Worker threads OpenEXR compresses (and decompresses) line blocks with: 0 for none (the
// default: the calling thread does it). The file's bytes do not depend on it.
void set_exr_threads(int threads);
Image read_exr(const std::string& path);

// The sRGB transfer function of a linear value in [0, 1] to a byte (NaN and negatives give 0,
// values above 1 clamp to 255): what every preview, report thumbnail and heatmap encodes with.
unsigned char srgb_byte(float linear);

// An 8-bit sRGB preview of R G B, values clamped to [0,1] after `gain`; with an A channel an
// RGBA PNG (straight alpha: colours are divided by A where 0 < A < 1, since the image's are
// premultiplied), so a silhouette shows even where the colour is black.
void write_png_preview(const std::string& path, const Image& image, float gain = 1.0f);
// An 8-bit RGB PNG from interleaved bytes (heatmaps, category maps).
void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<unsigned char>& rgb);

}  // namespace reyes
