// The forward error model of the float pipeline (docs/verification.md section 7): a bound on
// how far a float implementation's result can lie from the exact one, from the magnitudes of
// the operands each stage rounded and the number of roundings, never from the ULPs of the
// result. Two float implementations (the CPU reference, the GPU's production build, a build
// with FMA contraction) each lie within their bound of the exact value, so they lie within the
// sum of both bounds of each other; the double reference lies within a bound 2^29 times smaller.
//
// Every count here mirrors a stage function; the comment beside it names the function. The
// model is first order (products of two error terms are left out: they are below u^2 of the
// magnitudes) with explicit slack factors where a term is approximated. Whether it holds is
// measured, not assumed: dump-diff reports the measured float error against the double render
// divided by this bound for every quantity (a ratio above 1 is a bug in the bound).
#pragma once

#include <cmath>

#include "reyes/core/camera.h"
#include "reyes/core/hd.h"
#include "reyes/core/vec.h"

namespace reyes::float_error {

// The unit roundoff u of a scalar type: half its machine epsilon (round to nearest).
template <typename T>
REYES_HDI constexpr double unit_roundoff() {
  return sizeof(T) == 4 ? 5.9604644775390625e-8 : 1.1102230246251565e-16;
}
inline constexpr double kFloatU = 5.9604644775390625e-8;
inline constexpr double kDoubleU = 1.1102230246251565e-16;

// gamma_n = n u / (1 - n u): the relative error of n successive roundings (Higham, Accuracy
// and Stability of Numerical Algorithms, lemma 3.1). A sum of n products with or without fused
// multiply-adds is within gamma_n of its exact value relative to the sum of |terms|.
REYES_HDI double gamma(double n, double u) {
  return n * u / (1.0 - n * u);
}

// ---- Positions: the Bezier path (bezier.h, split_item.h, dice.h) ----

// Roundings of each control point along the way to a leaf:
// - the scene's double camera-space patch converted to the renderer's scalar: 1;
// - each split level (de_casteljau_half): three nested midpoints (a + b) * 0.5, each one
//   rounded addition (the halving is exact): 3 per level. Every intermediate is a convex
//   combination of the level's control points, so each rounding is at most u times the
//   largest coordinate M of the primitive's control points.
inline constexpr int kConvertRoundings = 1;
inline constexpr int kSplitRoundingsPerLevel = 3;

// Absolute error of one coordinate of a leaf's control points after `depth` splits, for a
// primitive whose control points have that coordinate at most `magnitude` in absolute value.
REYES_HDI double leaf_control_error(double magnitude, int depth, double u) {
  return gamma(kConvertRoundings + kSplitRoundingsPerLevel * depth, u) * magnitude;
}

// Roundings of evaluate_patch / patch_position at one parameter pair:
// - each Bernstein weight (bernstein3) is three factors from {t, 1 - t, 3} multiplied, 1 - t
//   rounded once: within gamma_5 of the exact weight at the computed parameter;
// - each weighted sum of four (weighted4) is within gamma_4 of its terms' magnitudes;
// - rows then columns: the weights sum to one, so each pass adds gamma_(5+4) of M.
// Crack-free edge vertices placed on a chord between two edge points (leaf_edge_vertex) add an
// interpolation A + (B - A) f: 3 roundings of at most 2M.
inline constexpr int kWeightRoundings = 5;
inline constexpr int kSumRoundings = 4;
inline constexpr int kEvaluationRoundings = 2 * (kWeightRoundings + kSumRoundings);
inline constexpr int kChordRoundings = 3 * 2;

// The parameter of a grid vertex, i / nu (and the crack-free edge parameters), is one rounded
// division: within u of exact relative to a parameter in [0, 1]. Moving the evaluation point by
// that moves P by at most u (|dP/ds| + |dP/dt|) in the leaf's own parameters.
inline constexpr double kParameterRoundings = 1;

// Bound on |P_c - exact P_c| for one coordinate c of a grid vertex on a leaf `depth` splits
// below its primitive. `magnitude`: max |control point coordinate c| over the primitive's keys;
// `dPds_c`, `dPdt_c`: |coordinate c| of the leaf-parameter derivatives at the vertex.
REYES_HDI double position_error(double magnitude, int depth, double dPds_c, double dPdt_c,
                                double u) {
  const double control = leaf_control_error(magnitude, depth, u);
  const double evaluate = gamma(kEvaluationRoundings + kChordRoundings, u) * magnitude;
  return control + evaluate + kParameterRoundings * u * (dPds_c + dPdt_c);
}

// Derivatives (bernstein3_derivative): the four weights of a cubic's derivative have absolute
// parts summing to at most 6 (6 (s + t)^2 with s + t = 1), each weight within gamma_3 of its
// parts. evaluate_patch takes dP/ds with derivative weights over the control points (errors
// and rounding at the control points' magnitude M), then position weights over those rows
// (rounding at the derivative's own magnitude); dP/dt with position weights over the control
// points first (rows within gamma_9 of M), then derivative weights over the rows. The leaf's
// control-point errors reach either derivative through the weights: 6 times. A rounded
// parameter moves a derivative by u times the second derivatives there.
inline constexpr double kDerivativeWeightSum = 6;
inline constexpr int kDerivativeWeightRoundings = 3;

// |dP/ds_c - exact| at a vertex: `d_c` = |dP/ds_c|, `second_c` = |d2P/ds2_c| + |d2P/dsdt_c|.
REYES_HDI double derivative_s_error(double magnitude, int depth, double d_c, double second_c,
                                    double u) {
  const double control = kDerivativeWeightSum * leaf_control_error(magnitude, depth, u);
  const double first =
      kDerivativeWeightSum * gamma(kDerivativeWeightRoundings + kSumRoundings, u) * magnitude;
  const double second = gamma(kWeightRoundings + kSumRoundings, u) * (d_c + second_c);
  return control + first + second + kParameterRoundings * u * second_c;
}

// |dP/dt_c - exact|: `second_c` = |d2P/dt2_c| + |d2P/dsdt_c|.
REYES_HDI double derivative_t_error(double magnitude, int depth, double second_c, double u) {
  const double control = kDerivativeWeightSum * leaf_control_error(magnitude, depth, u);
  const double rows = kDerivativeWeightSum * gamma(kWeightRoundings + kSumRoundings, u) * magnitude;
  const double second =
      kDerivativeWeightSum * gamma(kDerivativeWeightRoundings + kSumRoundings, u) * magnitude;
  return control + rows + second + kParameterRoundings * u * second_c;
}

// ---- Normals: the angle of a cross product ----

// The angle (radians) between a computed cross product a x b and the exact one n, when a and b
// are within |da| and |db| (Euclidean) of exact and their components along n's direction within
// da_n and db_n. Only the parts of the errors along n tilt the product: da_n |b| + |a| db_n, with
// the product of the errors |da| |db| and the product's own rounding (each component two
// products and a difference: sqrt(3) gamma_2 |a| |b|); the parts in the plane of a and b only
// scale it, by up to |da| |b| + |a| |db|. `cross_length`: |n|. Returns pi (no bound) when the
// perturbation reaches the product's length.
REYES_HDI double cross_angle_error(double a_len, double b_len, double da, double db, double da_n,
                                   double db_n, double cross_length, double u) {
  const double tilt =
      da_n * b_len + a_len * db_n + da * db + 1.7320508075688772 * gamma(2, u) * a_len * b_len;
  const double along = cross_length - (da * b_len + a_len * db) - tilt;
  if (!(along > 0)) return 3.141592653589793;
  return std::atan(tilt / along) * (1 + 1e-9);
}

// normalize / normalize_or (vec.h): a dot product (gamma_3), a square root, a division and a
// product per component: the direction of the result within sqrt(3) gamma_6 of the input's.
REYES_HDI double normalize_angle_error(double u) {
  return 1.7320508075688772 * gamma(6, u);
}

// ---- Displacement (displacement.h) ----

// displace_along: P + N (moved / |N|). The direction's error (the normal's angle plus its
// normalisation) moves the point by up to |moved| times it, perpendicular to the normal; the
// amount's own error moves it along the normal; the product and the addition round at the
// result's magnitude. Returned apart, so the perpendicular part can be projected: `along` per
// component (n_c: the unit normal's component), `perpendicular` as a length.
struct DisplacedError {
  double along[3];
  double perpendicular;
};
REYES_HDI DisplacedError displaced_position_error(const double position_error[3], double moved,
                                                  double normal_angle, double moved_error,
                                                  const double displaced[3], const double n[3],
                                                  double u) {
  DisplacedError e;
  const double m = std::fabs(moved);
  for (int c = 0; c < 3; ++c)
    e.along[c] = position_error[c] + moved_error * std::fabs(n[c]) +
                 gamma(2, u) * (std::fabs(displaced[c]) + m * std::fabs(n[c]));
  const double angle = normal_angle < 2.0 ? normal_angle : 2.0;  // a chord is at most 2
  e.perpendicular = m * (angle + normalize_angle_error(u));
  return e;
}
// The bound of component c of a displaced point: its part along the axes and the
// perpendicular length's largest component, sqrt(1 - n_c^2) of it.
REYES_HDI double displaced_component_error(const DisplacedError& e, const double n[3], int c) {
  const double s2 = 1.0 - n[c] * n[c];
  return e.along[c] + e.perpendicular * std::sqrt(s2 > 0 ? s2 : 0.0);
}

// bump_profile: x = f s rounds (and s = s0 + u (s1 - s0) before it: 3 roundings of |x| in all),
// the fraction is exact, 16 g^2 with g = f (1 - f) rounds 5 times; the profile's slope is at
// most 16 * 2 / (6 sqrt 3) = 3.08.
inline constexpr double kBumpSlope = 3.0792;
REYES_HDI double bump_amount_error(double amplitude, double xs, double xt, double u) {
  return std::fabs(amplitude) *
         (gamma(2 * 5 + 2, u) + kBumpSlope * gamma(3, u) * (std::fabs(xs) + std::fabs(xt)));
}

// height_map_lookup: the texel coordinate s * width - 0.5 (and s before it) carries 3 roundings
// of its magnitude, so the bilinear value moves by the largest step between neighbouring texels
// around the lookup times that; the interpolation itself (two lerps, 3 roundings each) rounds
// at those texels' largest magnitude.
REYES_HDI double height_map_amount_error(double Km, double sx, double ty, double local_step,
                                         double local_texel, double u) {
  const double coordinate = gamma(3, u) * (std::fabs(sx) + std::fabs(ty) + 1.0);
  return std::fabs(Km) * (local_step * coordinate + gamma(6, u) * local_texel);
}

// ---- Projection and the fixed-point snap (camera.h, fixed_point.h) ----

// One raster coordinate (project_to_raster): perspective x_r = (x * (c / z) - left) * scale.
// A position error (ex, ez) moves it by scale * (c / z) (ex + |x / z| ez); the division c / z, the
// two products and the subtraction round, and the camera's constants (c, the scale) converted
// to the renderer's scalar differ from exact by a rounding each (5 of (sx + left), 3 of sx).
// Orthographic: x_r = (x - left) * scale. `screen_x` = x c / z (or x), `left` the screen edge.
REYES_HDI double raster_error(bool perspective, double x, double z, double ex, double ez, double c,
                              double left, double scale, double u) {
  const double ax = std::fabs(x), az = std::fabs(z);
  const double moved = perspective ? scale * (c / az) * (ex + ax * ez / az) : scale * ex;
  const double sx = perspective ? ax * c / az : ax;
  const double rounding = gamma(5, u) * scale * (sx + std::fabs(left)) + gamma(3, u) * sx * scale;
  return moved + rounding;
}

// Both raster coordinates of camera-space point (x, y, z) whose coordinates are within e[].
REYES_HDI void raster_position_error(const CameraT<double>& cam, double x, double y, double z,
                                     const double e[3], double u, double& ex, double& ey) {
  const bool persp = cam.projection == Projection::kPerspective;
  ex = raster_error(persp, x, z, e[0], e[2], cam.inv_tan_half_fov, cam.screen_left,
                    raster_scale_x(cam), u);
  ey = raster_error(persp, y, z, e[1], e[2], cam.inv_tan_half_fov, cam.screen_top,
                    raster_scale_y(cam), u);
}

// The thin-lens shift (lens_shift_raster): k(z) = R c (1/F - 1/z) times the lens coordinate and
// the raster scale. A depth error ez moves 1/z by ez / z^2; the two divisions, the difference
// (which cancels near the focal plane: rounded at 1/F + 1/z) and three products round.
REYES_HDI double lens_shift_error(double z, double ez, double lens_radius, double c,
                                  double focal_distance, double lens_coord, double scale,
                                  double u) {
  const double az = std::fabs(z);
  const double inv = 1.0 / focal_distance + 1.0 / az;
  return std::fabs(lens_coord) * lens_radius * c * scale * (ez / (az * az) + gamma(6, u) * inv);
}

// snapped_units: floor(v * 256 + 0.5). The product is exact; the addition rounds at |v * 256|.
// A coordinate within `error` pixels of exact (on either implementation) snaps to the same unit
// as exact unless it lies within that distance (plus the addition's rounding) of a rounding
// boundary. Returns the distance, in units, from the boundary minus what the errors may take.
REYES_HDI double snap_margin(double raster, double error_px, double u) {
  const double q = raster * 256.0 + 0.5;
  const double frac = q - std::floor(q);
  const double to_boundary = frac < 0.5 ? frac : 1.0 - frac;
  return to_boundary - (256.0 * error_px + 2.0 * u * std::fabs(q));
}

// ---- Motion keys (motion.h) ----

// interpolate_keys: a + (b - a) w, with w = (t - t0) / span rounded twice: the keys' errors
// (their larger), the weight's 2 roundings times |b - a|, and the difference, product and sum.
REYES_HDI double key_interpolation_error(double ea, double eb, double a, double b, double u) {
  const double ba = std::fabs(b - a);
  return (ea > eb ? ea : eb) + gamma(2, u) * ba + gamma(3, u) * (std::fabs(a) + ba);
}

// ---- Samples (rasterize.h, grid.h) ----

// interpolate: three integer edge values converted (exact up to 2^24 units, else 1 rounding),
// three products, two additions, one division: a convex combination of the corners' values
// within gamma_7 of the largest magnitude, plus the corners' own errors (the weights sum to 1).
inline constexpr int kInterpolationRoundings = 7;
// resolve_sample_color: corner_weights (a conversion, a reciprocal and a product: 3
// roundings) then four products and three sums.
inline constexpr int kColorResolveRoundings = 3 + 4;

REYES_HDI double interpolation_error(double corner_error, double magnitude, double u) {
  return corner_error + gamma(kInterpolationRoundings, u) * magnitude;
}

// When a corner may snap to a neighbouring unit (snap_margin <= 0), the corner moves by up to
// sqrt(2) units and an affine value over the triangle changes at a fixed sample by at most
// its gradient times that (the sample is a convex combination of the moved corners). The value
// stays within the triangle's corner range either way.
inline constexpr double kSnapShiftUnits = 1.4142135623730951;

REYES_HDI double snap_shift_error(double gradient_per_unit, double corner_range) {
  const double g = gradient_per_unit * kSnapShiftUnits;
  return g < corner_range ? g : corner_range;
}

// Edges a moved corner can carry across a sample: within this many units of the edge's line.
inline constexpr double kCoverageReachUnits = 2.0;

}  // namespace reyes::float_error
