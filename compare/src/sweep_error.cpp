#include "reyes/compare/sweep_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "reyes/compare/image_metrics.h"
#include "reyes/compare/ssim.h"

namespace reyes {

namespace {

constexpr float kNoHitDepth = 3.0e38f;  // the renderer writes 3.4e38 where nothing was hit

bool covered_depth(float z) {
  return std::isfinite(z) && z < kNoHitDepth;
}

}  // namespace

std::vector<uint8_t> silhouette_band(const Image& ref, int radius, double depth_jump) {
  const int ca = ref.channel_index("A"), cz = ref.channel_index("Z");
  if (ca < 0 || cz < 0)
    throw std::invalid_argument("silhouette band: the reference has no A or Z channel");
  const int w = ref.width, h = ref.height;
  std::vector<uint8_t> edge(size_t(w) * size_t(h), 0);
  const auto differs = [&](int x0, int y0, int x1, int y1) {
    const float a0 = ref.at(x0, y0, ca), a1 = ref.at(x1, y1, ca);
    if (std::fabs(a0 - a1) > 0.01f) return true;
    const float z0 = ref.at(x0, y0, cz), z1 = ref.at(x1, y1, cz);
    if (!covered_depth(z0) || !covered_depth(z1)) return false;
    return std::fabs(double(z0) - z1) > depth_jump * std::min(std::fabs(z0), std::fabs(z1));
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = ref.at(x, y, ca);
      bool e = a > 0.001f && a < 0.999f;
      e = e || (x + 1 < w && differs(x, y, x + 1, y)) || (x > 0 && differs(x, y, x - 1, y));
      e = e || (y + 1 < h && differs(x, y, x, y + 1)) || (y > 0 && differs(x, y, x, y - 1));
      edge[size_t(y) * size_t(w) + size_t(x)] = e;
    }
  std::vector<uint8_t> band(edge.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!edge[size_t(y) * size_t(w) + size_t(x)]) continue;
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < w && yy < h) band[size_t(yy) * size_t(w) + size_t(xx)] = 1;
        }
    }
  return band;
}

namespace {

// The R G B mean error per pixel, mean-free (non-finite values count as 0).
std::vector<double> centred_error(const Image& test, const Image& ref) {
  const char* rgb[] = {"R", "G", "B"};
  int tc[3], rc[3];
  for (int k = 0; k < 3; ++k) tc[k] = test.channel_index(rgb[k]), rc[k] = ref.channel_index(rgb[k]);
  std::vector<double> e(size_t(test.width) * size_t(test.height), 0.0);
  double mean = 0;
  for (int y = 0; y < test.height; ++y)
    for (int x = 0; x < test.width; ++x) {
      double d = 0;
      for (int k = 0; k < 3; ++k) {
        const double t = test.at(x, y, tc[k]), r = ref.at(x, y, rc[k]);
        if (std::isfinite(t) && std::isfinite(r)) d += (t - r) / 3.0;
      }
      e[size_t(y) * size_t(test.width) + size_t(x)] = d;
      mean += d;
    }
  mean /= double(std::max<size_t>(e.size(), 1));
  for (double& v : e) v -= mean;
  return e;
}

double autocorrelation(const std::vector<double>& e, int w, int h, int lag) {
  double var = 0;
  for (double v : e) var += v * v;
  var /= double(std::max<size_t>(e.size(), 1));
  if (!(var > 0)) return 0;
  double cov = 0;
  int64_t pairs = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = e[size_t(y) * size_t(w) + size_t(x)];
      if (x + lag < w) cov += v * e[size_t(y) * size_t(w) + size_t(x + lag)], ++pairs;
      if (y + lag < h) cov += v * e[size_t(y + lag) * size_t(w) + size_t(x)], ++pairs;
    }
  return pairs ? cov / double(pairs) / var : 0;
}

}  // namespace

double error_autocorrelation(const Image& test, const Image& ref, int lag) {
  return autocorrelation(centred_error(test, ref), test.width, test.height, lag);
}

PointError point_error(const Image& test, const Image& ref, const std::vector<uint8_t>& band) {
  const std::vector<std::string> rgb = {"R", "G", "B"};
  DiffThresholds th;
  th.channels = {"R", "G", "B"};
  const DiffResult d = compare(test, ref, th);
  if (d.verdict == DiffVerdict::kMismatch) throw std::invalid_argument(d.mismatch);
  if (band.size() != size_t(test.width) * size_t(test.height))
    throw std::invalid_argument("point error: the band does not match the image size");
  const int ta = test.channel_index("A"), ra = ref.channel_index("A");
  if (ta < 0 || ra < 0) throw std::invalid_argument("point error: an image has no A channel");
  PointError e;
  e.rmse = d.rmse;
  e.psnr = d.psnr;
  e.mean_abs_error = d.mean_abs_error;
  e.max_abs_error = d.max_abs_error;
  e.ssim = ssim(test, ref, rgb);
  double sq[2] = {0, 0}, ab[2] = {0, 0};
  int64_t values[2] = {0, 0}, pixels[2] = {0, 0};
  int tc[3], rc[3];
  for (int k = 0; k < 3; ++k)
    tc[k] = test.channel_index(rgb[size_t(k)]), rc[k] = ref.channel_index(rgb[size_t(k)]);
  for (int y = 0; y < test.height; ++y)
    for (int x = 0; x < test.width; ++x) {
      const int in_band = band[size_t(y) * size_t(test.width) + size_t(x)] ? 1 : 0;
      ++pixels[in_band];
      for (int k = 0; k < 3; ++k) {
        const double t = test.at(x, y, tc[k]), r = ref.at(x, y, rc[k]);
        if (!std::isfinite(t) || !std::isfinite(r)) continue;
        sq[in_band] += (t - r) * (t - r);
        ab[in_band] += std::fabs(t - r);
        ++values[in_band];
      }
      const float r_alpha = ref.at(x, y, ra), t_alpha = test.at(x, y, ta);
      if (!in_band && r_alpha >= 0.999f && !(t_alpha >= r_alpha - 0.1f)) ++e.see_through_pixels;
    }
  e.interior_pixels = pixels[0];
  e.band_pixels = pixels[1];
  e.rmse_interior = values[0] ? std::sqrt(sq[0] / double(values[0])) : 0;
  e.rmse_band = values[1] ? std::sqrt(sq[1] / double(values[1])) : 0;
  e.mae_interior = values[0] ? ab[0] / double(values[0]) : 0;
  e.mae_band = values[1] ? ab[1] / double(values[1]) : 0;
  const std::vector<double> centred = centred_error(test, ref);
  e.error_corr_lag1 = autocorrelation(centred, test.width, test.height, 1);
  e.error_corr_peak = -1;
  for (int lag = 2; lag <= 16; ++lag) {
    const double r = autocorrelation(centred, test.width, test.height, lag);
    // The smallest lag of a tie: a period's multiples correlate as much as the period.
    if (r > e.error_corr_peak + 1e-9) e.error_corr_peak = r, e.error_corr_peak_lag = lag;
  }
  return e;
}

void to_json(nlohmann::json& j, const PointError& e) {
  j = {{"rmse", e.rmse},
       {"psnr", std::isfinite(e.psnr) ? nlohmann::json(e.psnr) : nlohmann::json(nullptr)},
       {"ssim", e.ssim},
       {"mean_abs_error", e.mean_abs_error},
       {"max_abs_error", e.max_abs_error},
       {"rmse_band", e.rmse_band},
       {"rmse_interior", e.rmse_interior},
       {"mae_band", e.mae_band},
       {"mae_interior", e.mae_interior},
       {"band_pixels", e.band_pixels},
       {"interior_pixels", e.interior_pixels},
       {"see_through_pixels", e.see_through_pixels},
       {"error_corr_lag1", e.error_corr_lag1},
       {"error_corr_peak", e.error_corr_peak},
       {"error_corr_peak_lag", e.error_corr_peak_lag}};
}

void from_json(const nlohmann::json& j, PointError& e) {
  e.rmse = j.at("rmse").get<double>();
  e.psnr =
      j.at("psnr").is_null() ? std::numeric_limits<double>::infinity() : j.at("psnr").get<double>();
  e.ssim = j.at("ssim").get<double>();
  e.mean_abs_error = j.at("mean_abs_error").get<double>();
  e.max_abs_error = j.at("max_abs_error").get<double>();
  e.rmse_band = j.at("rmse_band").get<double>();
  e.rmse_interior = j.at("rmse_interior").get<double>();
  e.mae_band = j.at("mae_band").get<double>();
  e.mae_interior = j.at("mae_interior").get<double>();
  e.band_pixels = j.at("band_pixels").get<int64_t>();
  e.interior_pixels = j.at("interior_pixels").get<int64_t>();
  e.see_through_pixels = j.at("see_through_pixels").get<int64_t>();
  e.error_corr_lag1 = j.at("error_corr_lag1").get<double>();
  e.error_corr_peak = j.at("error_corr_peak").get<double>();
  e.error_corr_peak_lag = j.at("error_corr_peak_lag").get<int>();
}

}  // namespace reyes
