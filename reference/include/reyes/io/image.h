// A float image with named channels (R G B A Z, plus extras such as moments), and its
// EXR / PNG input and output.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace reyes {

struct Image {
  int width = 0, height = 0;
  std::vector<std::string> channels;  // e.g. {"R", "G", "B", "A", "Z"}
  std::vector<float> data;            // interleaved: ((y * width) + x) * channels.size() + c
  std::map<std::string, std::string> metadata;  // written to / read from the EXR header

  Image() = default;
  Image(int w, int h, std::vector<std::string> names)
      : width(w),
        height(h),
        channels(std::move(names)),
        data(size_t(w) * size_t(h) * channels.size(), 0.0f) {}

  int channel_count() const { return int(channels.size()); }
  // -1 when absent.
  int channel_index(const std::string& name) const {
    for (size_t i = 0; i < channels.size(); ++i)
      if (channels[i] == name) return int(i);
    return -1;
  }
  float& at(int x, int y, int c) {
    return data[(size_t(y) * size_t(width) + size_t(x)) * channels.size() + size_t(c)];
  }
  float at(int x, int y, int c) const {
    return data[(size_t(y) * size_t(width) + size_t(x)) * channels.size() + size_t(c)];
  }
};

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
Image read_exr(const std::string& path);

// An 8-bit sRGB preview of R G B (alpha ignored, values clamped to [0,1] after `gain`).
void write_png_preview(const std::string& path, const Image& image, float gain = 1.0f);
// An 8-bit RGB PNG from interleaved bytes (heatmaps, category maps).
void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<unsigned char>& rgb);

}  // namespace reyes
