// A float image with named channels (R G B A Z, plus extras such as moments): what a frame
// produces and what the checks compare. Its file formats live in reyes/io/image_io.h.
#pragma once

#include <map>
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

}  // namespace reyes
