// 8-bit PNG output through stb_image_write (previews and false-colour maps), written atomically.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "reyes/io/image_io.h"

// Static linkage: the stb functions stay private to this file, so another translation unit that
// also instantiates stb_image_write cannot clash with it.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace reyes {
namespace io_detail {
// Defined in exr_io.cpp.
std::string create_temp_beside(const std::string& path, int* fd_out);
void commit_temp(const std::string& temp, const std::string& path);
void remove_temp(const std::string& temp) noexcept;
}  // namespace io_detail

namespace {

struct FdSink {
  int fd;
  int error = 0;
};

void write_to_fd(void* context, void* data, int size) {
  auto* sink = static_cast<FdSink*>(context);
  const char* p = static_cast<const char*>(data);
  while (size > 0 && sink->error == 0) {
    ssize_t n = ::write(sink->fd, p, size_t(size));
    if (n < 0) {
      if (errno == EINTR) continue;
      sink->error = errno;
      break;
    }
    p += n;
    size -= int(n);
  }
}

void write_png_atomic(const std::string& path, int width, int height, int components,
                      const unsigned char* pixels) {
  int fd = -1;
  std::string temp = io_detail::create_temp_beside(path, &fd);
  FdSink sink{fd};
  int ok = stbi_write_png_to_func(write_to_fd, &sink, width, height, components, pixels,
                                  width * components);
  int close_rc = ::close(fd);
  if (!ok || sink.error != 0 || close_rc != 0) {
    std::string why = sink.error ? std::strerror(sink.error)
                                 : (close_rc != 0 ? std::strerror(errno) : "PNG encoder failed");
    io_detail::remove_temp(temp);
    throw ImageError("cannot write '" + path + "': " + why);
  }
  io_detail::commit_temp(temp, path);
}

}  // namespace

unsigned char srgb_byte(float linear) {
  // NaN and negatives map to 0; values above 1 clamp to 1.
  float v = linear > 0.0f ? (linear < 1.0f ? linear : 1.0f) : 0.0f;
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  int b = int(s * 255.0f + 0.5f);
  return (unsigned char)(b < 0 ? 0 : (b > 255 ? 255 : b));
}

void write_png_preview(const std::string& path, const Image& image, float gain) {
  if (image.width <= 0 || image.height <= 0)
    throw ImageError("cannot write '" + path + "': image is empty");
  size_t nc = image.channels.size();
  size_t npix = size_t(image.width) * size_t(image.height);
  if (nc == 0 || image.data.size() != npix * nc)
    throw ImageError("cannot write '" + path + "': pixel data does not match " +
                     std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                     std::to_string(nc));
  int ci[3] = {image.channel_index("R"), image.channel_index("G"), image.channel_index("B")};
  if (ci[0] < 0 && ci[1] < 0 && ci[2] < 0) {
    if (nc != 1) throw ImageError("cannot write '" + path + "': image has no R, G or B channel");
    ci[0] = ci[1] = ci[2] = 0;  // a single-channel image previews as grey
  }
  // The image's colours are premultiplied by coverage (as EXR's are); PNG's alpha is straight,
  // so an edge pixel's colour is divided by its alpha and a viewer's compositing restores it.
  const int alpha = image.channel_index("A");
  const size_t components = alpha >= 0 ? 4 : 3;
  std::vector<unsigned char> pixels(npix * components);
  for (size_t i = 0; i < npix; ++i) {
    const float a = alpha >= 0 ? image.data[i * nc + size_t(alpha)] : 1.0f;
    const float unpremultiply = a > 0.0f && a < 1.0f ? 1.0f / a : 1.0f;
    for (int k = 0; k < 3; ++k)
      pixels[i * components + size_t(k)] =
          ci[k] < 0 ? 0 : srgb_byte(image.data[i * nc + size_t(ci[k])] * unpremultiply * gain);
    if (alpha >= 0) {
      const float clamped = a > 0.0f ? (a < 1.0f ? a : 1.0f) : 0.0f;  // NaN -> 0
      pixels[i * components + 3] = (unsigned char)(clamped * 255.0f + 0.5f);
    }
  }
  write_png_atomic(path, image.width, image.height, int(components), pixels.data());
}

void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<unsigned char>& rgb) {
  if (width <= 0 || height <= 0) throw ImageError("cannot write '" + path + "': image is empty");
  if (rgb.size() != size_t(width) * size_t(height) * 3)
    throw ImageError("cannot write '" + path + "': " + std::to_string(rgb.size()) +
                     " bytes given for a " + std::to_string(width) + "x" + std::to_string(height) +
                     " RGB image");
  write_png_atomic(path, width, height, 3, rgb.data());
}

}  // namespace reyes
