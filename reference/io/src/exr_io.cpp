// EXR input and output through OpenEXR 3's general (multi-channel) interface.
//
// Writes go to a uniquely named temporary file beside the destination and are renamed over it
// only once OpenEXR has written every scanline, so a failed write leaves neither a partial file
// nor a damaged previous image.
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/openexr.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <random>
#include <set>

#include "reyes/frame/resource_limits.h"
#include "reyes/io/dump.h"
#include "reyes/io/image_io.h"

namespace reyes {
namespace io_detail {

// Creates (O_EXCL, mode 0666 & ~umask) a new empty file named `path + ".tmp-XXXXXX"` and returns
// its name; `fd_out` receives the open descriptor (the caller closes it). Throws ImageError.
std::string create_temp_beside(const std::string& path, int* fd_out) {
  static std::atomic<unsigned> counter{0};
  static const char kAlphabet[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device rd;
  std::mt19937 rng(rd() ^ (unsigned(::getpid()) << 8) ^ counter.fetch_add(1));
  for (int attempt = 0; attempt < 64; ++attempt) {
    std::string name = path + ".tmp-";
    for (int i = 0; i < 6; ++i) name += kAlphabet[rng() % (sizeof(kAlphabet) - 1)];
    int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      *fd_out = fd;
      return name;
    }
    if (errno != EEXIST)
      throw ImageError("cannot write '" + path + "': cannot create temporary file '" + name +
                       "': " + std::strerror(errno));
  }
  throw ImageError("cannot write '" + path + "': no free temporary file name beside it");
}

// Renames `temp` over `path`; removes `temp` and throws ImageError when that fails.
void commit_temp(const std::string& temp, const std::string& path) {
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    int err = errno;
    std::remove(temp.c_str());
    throw ImageError("cannot write '" + path + "': rename from '" + temp +
                     "' failed: " + std::strerror(err));
  }
}

void remove_temp(const std::string& temp) noexcept {
  std::remove(temp.c_str());
}

}  // namespace io_detail

namespace {

bool is_rgba(const std::string& name) {
  return name == "R" || name == "G" || name == "B" || name == "A";
}

// R G B A Z first (when present, in that order), then the rest alphabetically.
std::vector<std::string> canonical_order(std::vector<std::string> names) {
  static const char* kFirst[] = {"R", "G", "B", "A", "Z"};
  auto rank = [](const std::string& n) {
    for (int i = 0; i < 5; ++i)
      if (n == kFirst[i]) return i;
    return 5;
  };
  std::sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    int ra = rank(a), rb = rank(b);
    if (ra != rb) return ra < rb;
    return a < b;
  });
  return names;
}

void validate_for_write(const std::string& path, const Image& image) {
  auto fail = [&](const std::string& why) {
    throw ImageError("cannot write '" + path + "': " + why);
  };
  if (path.empty()) throw ImageError("cannot write an EXR: empty file name");
  if (image.width <= 0 || image.height <= 0)
    fail("image size " + std::to_string(image.width) + "x" + std::to_string(image.height) +
         " is empty");
  if (image.channels.empty()) fail("image has no channels");
  std::set<std::string> seen;
  for (const auto& c : image.channels) {
    if (c.empty()) fail("a channel has an empty name");
    if (!seen.insert(c).second) fail("channel '" + c + "' appears twice");
  }
  size_t expected = size_t(image.width) * size_t(image.height) * image.channels.size();
  if (image.data.size() != expected)
    fail("pixel data holds " + std::to_string(image.data.size()) + " floats, expected " +
         std::to_string(expected) + " (" + std::to_string(image.width) + "x" +
         std::to_string(image.height) + "x" + std::to_string(image.channels.size()) + ")");
  for (const auto& kv : image.metadata)
    if (kv.first.empty()) fail("a metadata entry has an empty name");
}

// EXR carries no checksum: a flipped bit in stored pixels reads back as another value with no
// error. Images this code writes carry one of their own (FNV-1a 64 over the size, the channel
// names and values as they will read back, in canonical channel order, and the metadata),
// checked on reading; an EXR without it (not written by reyes) is read unchecked.
constexpr const char* kChecksumAttribute = "reyes:checksum";

// `value_of(channel, pixel)` gives the value as it will be read back.
template <typename ValueOf>
std::string content_checksum(int w, int h, const std::vector<std::string>& channels,
                             const std::map<std::string, std::string>& metadata, ValueOf value_of) {
  uint64_t sum = fnv1a64(&w, sizeof w);
  sum = fnv1a64(&h, sizeof h, sum);
  const size_t npix = size_t(w) * size_t(h);
  for (const std::string& name : canonical_order(channels)) {
    sum = fnv1a64(name.c_str(), name.size() + 1, sum);
    size_t c = 0;
    while (channels[c] != name) ++c;
    for (size_t i = 0; i < npix; ++i) {
      const float v = value_of(c, i);
      sum = fnv1a64(&v, sizeof v, sum);
    }
  }
  for (const auto& [key, value] : metadata) {
    if (key == kChecksumAttribute) continue;
    sum = fnv1a64(key.c_str(), key.size() + 1, sum);
    sum = fnv1a64(value.c_str(), value.size() + 1, sum);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)sum);
  return hex;
}

bool one_bit_apart(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  int bits = 0;
  for (size_t i = 0; i < a.size(); ++i)
    bits += __builtin_popcount(unsigned((unsigned char)a[i] ^ (unsigned char)b[i]));
  return bits == 1;
}

// No EXR compression expands more than this (deflate: ~1032; PIZ's Huffman runs: a few
// thousand): a file can hold at most this many times its size in pixels, plus slack.
constexpr double kMaxExrExpansion = 4096;

// OpenEXR 3.1's C++ reader trusts the sizes in a header: a string attribute that claims 2 GB
// is allocated and cleared before anything is read, and a data window the file cannot hold
// makes it allocate line buffers for it (both found by fuzz_exr). OpenEXRCore's strict header
// parser checks every attribute against the file, so it vets the header first, and the pixel
// buffer the header asks for is held to what the file's size can hold and the machine's
// available memory.
void check_header_with_core(const std::string& path, uint64_t file_bytes) {
  struct Captured {
    std::string message;
  } captured;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &captured;
  init.flags |= EXR_CONTEXT_FLAG_STRICT_HEADER;
  init.error_handler_fn = [](exr_const_context_t ctxt, exr_result_t, const char* message) {
    void* user = nullptr;
    exr_get_user_data(ctxt, &user);
    auto* c = static_cast<Captured*>(user);
    if (c && c->message.empty()) c->message = message;
  };
  exr_context_t ctxt = nullptr;
  exr_result_t rv = exr_start_read(&ctxt, path.c_str(), &init);
  exr_attr_box2i_t window{};
  const exr_attr_chlist_t* channels = nullptr;
  if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(ctxt, 0, &window);
  if (rv == EXR_ERR_SUCCESS) rv = exr_get_channels(ctxt, 0, &channels);
  const int channel_count = channels ? channels->num_channels : 0;
  if (ctxt) exr_finish(&ctxt);
  if (rv != EXR_ERR_SUCCESS || !captured.message.empty())
    throw ImageError(
        "cannot read '" + path + "': invalid EXR header: " +
        (captured.message.empty() ? exr_get_default_error_message(rv) : captured.message));
  const double w = double(window.max.x) - window.min.x + 1;
  const double h = double(window.max.y) - window.min.y + 1;
  const double bytes = w * h * std::max(channel_count, 1) * sizeof(float);
  const std::string size = std::to_string(int64_t(w)) + "x" + std::to_string(int64_t(h)) +
                           " pixels of " + std::to_string(channel_count) + " channels";
  if (bytes > double(file_bytes) * kMaxExrExpansion + (1 << 20))
    throw ImageError("cannot read '" + path + "': its header claims " + size + ", more than a " +
                     std::to_string(file_bytes) + "-byte file can hold (truncated or corrupt)");
  const uint64_t available = available_memory_bytes();
  if (available != 0 && bytes > double(available))
    throw ImageError("cannot read '" + path + "': " + size + " need " + format_bytes(bytes) +
                     ", more than the available " + format_bytes(double(available)));
}

}  // namespace

void set_exr_threads(int threads) {
  Imf::setGlobalThreadCount(threads);
}

void write_exr(const std::string& path, const Image& image, ExrPixelType pixel_type) {
  validate_for_write(path, image);

  const int w = image.width, h = image.height;
  const size_t nc = image.channels.size();
  const size_t npix = size_t(w) * size_t(h);

  // Half channels need their own buffers; float channels are read straight from `image.data`.
  std::vector<std::vector<half>> half_planes;
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;
  Imf::FrameBuffer fb;
  try {
    header.insert(kChecksumAttribute,
                  Imf::StringAttribute(content_checksum(
                      w, h, image.channels, image.metadata, [&](size_t c, size_t i) {
                        const float v = image.data[i * nc + c];
                        return pixel_type == ExrPixelType::kHalf && is_rgba(image.channels[c])
                                   ? float(half(v))
                                   : v;
                      })));
    for (const auto& kv : image.metadata) {
      if (kv.first == kChecksumAttribute) continue;
      auto existing = header.find(kv.first);
      if (existing != header.end() &&
          !dynamic_cast<const Imf::StringAttribute*>(&existing.attribute()))
        throw ImageError("cannot write '" + path + "': metadata name '" + kv.first +
                         "' is a reserved EXR header attribute");
      header.insert(kv.first, Imf::StringAttribute(kv.second));
    }
    half_planes.reserve(nc);
    for (size_t c = 0; c < nc; ++c) {
      const std::string& name = image.channels[c];
      bool as_half = pixel_type == ExrPixelType::kHalf && is_rgba(name);
      if (as_half) {
        header.channels().insert(name, Imf::Channel(Imf::HALF));
        half_planes.emplace_back(npix);
        auto& plane = half_planes.back();
        for (size_t i = 0; i < npix; ++i) plane[i] = half(image.data[i * nc + c]);
        fb.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(plane.data()), sizeof(half),
                                   sizeof(half) * size_t(w)));
      } else {
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        char* base = reinterpret_cast<char*>(const_cast<float*>(image.data.data() + c));
        fb.insert(name,
                  Imf::Slice(Imf::FLOAT, base, sizeof(float) * nc, sizeof(float) * nc * size_t(w)));
      }
    }
  } catch (const ImageError&) {
    throw;
  } catch (const std::exception& e) {
    throw ImageError("cannot write '" + path + "': " + e.what());
  }

  int fd = -1;
  std::string temp = io_detail::create_temp_beside(path, &fd);
  ::close(fd);  // OpenEXR reopens the (empty) file by name
  try {
    {
      Imf::OutputFile out(temp.c_str(), header);
      out.setFrameBuffer(fb);
      out.writePixels(h);
    }  // the destructor flushes and closes the file
  } catch (const std::exception& e) {
    io_detail::remove_temp(temp);
    throw ImageError("cannot write '" + path + "': " + e.what());
  } catch (...) {
    io_detail::remove_temp(temp);
    throw ImageError("cannot write '" + path + "': unknown error");
  }
  io_detail::commit_temp(temp, path);
}

Image read_exr(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ImageError("cannot read '" + path + "': " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw ImageError("cannot read '" + path + "': it is a directory");
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw ImageError("cannot read '" + path + "': " + std::strerror(errno));
    std::fclose(f);
  }
  bool tiled = false, deep = false, multipart = false;
  if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multipart))
    throw ImageError("cannot read '" + path + "': not an OpenEXR file (bad magic number)");
  if (deep) throw ImageError("cannot read '" + path + "': deep EXR images are not supported");
  check_header_with_core(path, uint64_t(st.st_size));

  try {
    Imf::InputFile in(path.c_str());
    const Imf::Header& header = in.header();
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w64 = int64_t(dw.max.x) - dw.min.x + 1;
    const int64_t h64 = int64_t(dw.max.y) - dw.min.y + 1;
    if (w64 <= 0 || h64 <= 0 || w64 > (1 << 20) || h64 > (1 << 20))
      throw ImageError("cannot read '" + path + "': bad data window " + std::to_string(w64) + "x" +
                       std::to_string(h64));

    std::vector<std::string> names;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
        throw ImageError("cannot read '" + path + "': channel '" + it.name() +
                         "' is subsampled, which is not supported");
      names.push_back(it.name());
    }
    if (names.empty()) throw ImageError("cannot read '" + path + "': the file has no channels");
    // Before the pixel buffer is allocated: a truncated file, or one whose header promises
    // more pixels than this machine can hold, is refused.
    if (!in.isComplete())
      throw ImageError("cannot read '" + path + "': the file is incomplete (truncated?)");
    const double bytes = double(w64) * double(h64) * double(names.size()) * sizeof(float);
    const uint64_t available = available_memory_bytes();
    if (available != 0 && bytes > double(available))
      throw ImageError("cannot read '" + path + "': " + std::to_string(w64) + "x" +
                       std::to_string(h64) + " pixels of " + std::to_string(names.size()) +
                       " channels need " + format_bytes(bytes) + ", more than the available " +
                       format_bytes(double(available)));

    Image image(int(w64), int(h64), canonical_order(names));
    const size_t nc = image.channels.size();
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < nc; ++c)
      fb.insert(image.channels[c],
                Imf::Slice::Make(Imf::FLOAT, image.data.data() + c, dw, sizeof(float) * nc,
                                 sizeof(float) * nc * size_t(w64)));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);

    for (auto it = header.begin(); it != header.end(); ++it)
      if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        image.metadata[it.name()] = s->value();
    const auto stored = image.metadata.find(kChecksumAttribute);
    if (stored != image.metadata.end()) {
      const size_t n = image.channels.size();
      const std::string expected =
          content_checksum(image.width, image.height, image.channels, image.metadata,
                           [&](size_t c, size_t i) { return image.data[i * n + c]; });
      if (stored->second != expected)
        throw ImageError("cannot read '" + path +
                         "': checksum mismatch (the pixels or metadata are corrupted)");
      image.metadata.erase(stored);
    } else {
      // Images written before the checksum existed (fixtures/ref) have none and are read
      // unchecked; but a name one bit away from it is the checksum with its name corrupted.
      for (const auto& kv : image.metadata)
        if (one_bit_apart(kv.first, kChecksumAttribute))
          throw ImageError("cannot read '" + path + "': attribute '" + kv.first + "' is " +
                           kChecksumAttribute + " corrupted");
    }
    return image;
  } catch (const ImageError&) {
    throw;
  } catch (const std::exception& e) {
    throw ImageError("cannot read '" + path + "': " + e.what());
  } catch (...) {
    throw ImageError("cannot read '" + path + "': unknown error");
  }
}

}  // namespace reyes
