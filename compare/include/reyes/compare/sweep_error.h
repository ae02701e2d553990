// A sweep point's error against the converged reference: the global metrics (RMSE, PSNR,
// SSIM, mean absolute error) and the error split into the silhouette band and the interior,
// because a coarse rasterizer errs at edges (the nearest-neighbour fill) while a coarse
// shading rate or too few samples err everywhere. All over R G B. docs/tradeoffs.md.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "reyes/frame/image.h"

namespace reyes {

// Per pixel, 1 where the pixel is within `radius` pixels (a square) of a silhouette of the
// reference: a pixel whose alpha is partial, or differs from a 4-neighbour's by more than
// 0.01, or whose depth differs from a covered 4-neighbour's by more than `depth_jump`
// relative (one surface in front of another). Needs channels A and Z.
std::vector<uint8_t> silhouette_band(const Image& reference, int radius = 1,
                                     double depth_jump = 0.05);

struct PointError {
  double rmse = 0, psnr = 0, ssim = 1, mean_abs_error = 0, max_abs_error = 0;
  double rmse_band = 0, rmse_interior = 0;  // RMSE over the band's pixels and the others'
  double mae_band = 0, mae_interior = 0;
  int64_t band_pixels = 0, interior_pixels = 0;
  // Interior pixels (outside the band) the reference covers fully (alpha >= 0.999) that the
  // test leaves see-through by more than 0.1 in alpha: holes. (In the band, too few samples
  // alone move alpha that much.)
  int64_t see_through_pixels = 0;
  // Structure of the error (test - reference, mean of R G B): its normalized autocorrelation
  // at 1 pixel (x and y lags together; about 0 for white noise, near 1 for smooth or banded
  // error such as the coherent sampler's) and the highest one over lags 2..16 with its lag (a
  // periodic error, such as the repetitive sampler's tile, peaks at the tile size).
  double error_corr_lag1 = 0, error_corr_peak = 0;
  int error_corr_peak_lag = 0;
};

// The normalized autocorrelation of the R G B mean error at lag `lag` pixels along x and y
// together (0 when the error is constant).
double error_autocorrelation(const Image& test, const Image& reference, int lag);

// Throws std::invalid_argument when the sizes differ or a channel (R G B A) is missing.
PointError point_error(const Image& test, const Image& reference, const std::vector<uint8_t>& band);

void to_json(nlohmann::json& j, const PointError& e);  // PSNR of identical images: null
void from_json(const nlohmann::json& j, PointError& e);

}  // namespace reyes
