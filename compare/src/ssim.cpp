#include "reyes/compare/ssim.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace reyes {

namespace {

// Separable filtering with the normalised Gaussian over the "valid" region: output (x, y)
// is the weighted mean of the window whose top-left corner is (x, y).
std::vector<double> filter_valid(const std::vector<double>& in, int w, int h,
                                 const std::vector<double>& kernel) {
  const int n = int(kernel.size());
  const int ow = w - n + 1, oh = h - n + 1;
  std::vector<double> rows(size_t(ow) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < ow; ++x) {
      double s = 0;
      for (int k = 0; k < n; ++k)
        s += kernel[size_t(k)] * in[size_t(y) * size_t(w) + size_t(x + k)];
      rows[size_t(y) * size_t(ow) + size_t(x)] = s;
    }
  std::vector<double> out(size_t(ow) * size_t(oh));
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      double s = 0;
      for (int k = 0; k < n; ++k)
        s += kernel[size_t(k)] * rows[size_t(y + k) * size_t(ow) + size_t(x)];
      out[size_t(y) * size_t(ow) + size_t(x)] = s;
    }
  return out;
}

std::vector<double> channel_values(const Image& im, int c, double range) {
  std::vector<double> v(size_t(im.width) * size_t(im.height));
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const double value = im.at(x, y, c);
      v[size_t(y) * size_t(im.width) + size_t(x)] =
          std::isfinite(value) ? std::clamp(value, 0.0, range) : 0.0;
    }
  return v;
}

}  // namespace

double ssim(const Image& test, const Image& reference, const std::vector<std::string>& channels,
            const SsimOptions& o) {
  if (test.width != reference.width || test.height != reference.height)
    throw std::invalid_argument("ssim: image sizes differ");
  if (channels.empty() || test.width <= 0 || test.height <= 0)
    throw std::invalid_argument("ssim: nothing to compare");
  int window = std::min({o.window, test.width, test.height});
  if (window % 2 == 0) --window;
  window = std::max(window, 1);
  std::vector<double> kernel(size_t(window) * 1);
  double sum = 0;
  for (int i = 0; i < window; ++i) {
    const double d = i - (window - 1) / 2.0;
    kernel[size_t(i)] = std::exp(-d * d / (2 * o.sigma * o.sigma));
    sum += kernel[size_t(i)];
  }
  for (double& k : kernel) k /= sum;
  const double c1 = (o.k1 * o.dynamic_range) * (o.k1 * o.dynamic_range);
  const double c2 = (o.k2 * o.dynamic_range) * (o.k2 * o.dynamic_range);
  const int w = test.width, h = test.height;
  double total = 0;
  for (const std::string& name : channels) {
    const int ct = test.channel_index(name), cr = reference.channel_index(name);
    if (ct < 0 || cr < 0) throw std::invalid_argument("ssim: channel '" + name + "' is missing");
    const std::vector<double> a = channel_values(test, ct, o.dynamic_range);
    const std::vector<double> b = channel_values(reference, cr, o.dynamic_range);
    std::vector<double> aa(a.size()), bb(a.size()), ab(a.size());
    for (size_t i = 0; i < a.size(); ++i)
      aa[i] = a[i] * a[i], bb[i] = b[i] * b[i], ab[i] = a[i] * b[i];
    const std::vector<double> ma = filter_valid(a, w, h, kernel),
                              mb = filter_valid(b, w, h, kernel);
    const std::vector<double> maa = filter_valid(aa, w, h, kernel),
                              mbb = filter_valid(bb, w, h, kernel),
                              mab = filter_valid(ab, w, h, kernel);
    double s = 0;
    for (size_t i = 0; i < ma.size(); ++i) {
      const double va = maa[i] - ma[i] * ma[i], vb = mbb[i] - mb[i] * mb[i];
      const double cov = mab[i] - ma[i] * mb[i];
      s += (2 * ma[i] * mb[i] + c1) * (2 * cov + c2) /
           ((ma[i] * ma[i] + mb[i] * mb[i] + c1) * (va + vb + c2));
    }
    total += s / double(ma.size());
  }
  return total / double(channels.size());
}

}  // namespace reyes
