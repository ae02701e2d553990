// The image metrics against another implementation's values: SSIM, PSNR and RMSE as
// scikit-image computes them, Welch's t-test as SciPy computes it, on images both sides build
// from one integer generator (dyadic values, so both hold exactly the same numbers). The
// values are facts, printed by scripts/metric-reference-values (its header says how); a
// change to a metric's definition here shows as a difference from them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "reyes/compare/image_metrics.h"
#include "reyes/compare/ssim.h"
#include "reyes/compare/welch_test.h"

namespace reyes {
namespace {

// scripts/metric-reference-values on Debian 12: scikit-image 0.19.3, SciPy 1.10.1, NumPy 1.24.2.
constexpr double kSkimageSsim = 0.97367161918302159;
constexpr double kSkimagePsnr = 25.379150649607183;
constexpr double kSkimageRmse = 0.055156585144811428;
struct WelchFact {
  int x, y;
  double t, p;
};
const WelchFact kScipyWelch[] = {
    {0, 0, 1.9997688610785895, 0.063122485285110025},
    {1, 0, -1.1783689372153152, 0.25873524685466853},
    {2, 0, 0.35481365144380655, 0.73045832656176668},
    {3, 0, -1.8541358075777985, 0.080180220780370723},
    {0, 1, -0.10109727800653967, 0.92102265332277056},
    {1, 1, -1.3692873741920575, 0.18891055457277378},
    {2, 1, -2.113498327845948, 0.053712893106311999},
    {3, 1, -0.19640299046872875, 0.84657434901380757},
    {0, 2, -3.1001394502714725, 0.0069714859422239416},
    {1, 2, 0.25578337662174272, 0.80118904094187471},
    {2, 2, 0.080926152845597413, 0.9365460273278321},
    {3, 2, -0.48598155627697637, 0.63286623880223825},
};

// s = s * 1103515245 + 12345 mod 2^31, next() = s >> 16 (as the script's Lcg).
class Lcg {
 public:
  explicit Lcg(uint64_t seed) : s_(seed) {}
  uint64_t next() {
    s_ = (s_ * 1103515245u + 12345u) % (uint64_t(1) << 31);
    return s_ >> 16;
  }

 private:
  uint64_t s_;
};

// The script's image_pair: a ramp per channel, and the ramp plus noise (some values leave
// [0, 1], where PSNR and SSIM clamp and RMSE does not).
std::pair<Image, Image> image_pair(int w, int h) {
  Image ref(w, h, {"R", "G", "B", "A"}), test(w, h, {"R", "G", "B", "A"});
  Lcg rng(7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const int base = ((x * 7 + y * 3 + c * 11) % 64) * 4;
        const int noise = int(rng.next() % 49) - 24;
        ref.at(x, y, c) = float(base / 256.0);
        test.at(x, y, c) = float((base + noise) / 256.0);
      }
      ref.at(x, y, 3) = test.at(x, y, 3) = 1;
    }
  return {ref, test};
}

TEST(MetricReference, SsimPsnrRmseEqualScikitImage) {
  const auto [ref, test] = image_pair(40, 32);
  // Wang et al.'s settings: an 11-tap Gaussian of sigma 1.5, K1 0.01, K2 0.03, L 1.
  EXPECT_NEAR(ssim(test, ref, {"R", "G", "B"}), kSkimageSsim, 1e-12);
  DiffThresholds only_rgb;
  only_rgb.channels = {"R", "G", "B"};
  const DiffResult d = compare(test, ref, only_rgb);
  EXPECT_NEAR(d.psnr, kSkimagePsnr, 1e-10);
  EXPECT_NEAR(d.rmse, kSkimageRmse, 1e-14);
}

TEST(MetricReference, WelchEqualsScipyTtestInd) {
  const int w = 4, h = 3, n_a = 8, n_b = 12;
  Image a(w, h, {"R", "G", "B", "A"}), b(w, h, {"R", "G", "B", "A"});
  add_moment_channels(a);
  add_moment_channels(b);
  const MomentLayout la = MomentLayout::find(a), lb = MomentLayout::find(b);
  Lcg rng(11);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int shift = (x + w * y) % 9;
      for (int i = 0; i < n_a; ++i) {
        const float v[3] = {float((rng.next() % 65) / 64.0), 0, 0};
        add_sample_moments(a, la, x, y, v);
      }
      for (int i = 0; i < n_b; ++i) {
        const float v[3] = {float((rng.next() % 65 + shift) / 64.0), 0, 0};
        add_sample_moments(b, lb, x, y, v);
      }
    }
  WelchOptions o;
  o.channels = {"R"};  // one channel: a pixel's p is that channel's p
  o.worst_pixels = w * h;
  o.check_small_p_excess = false;
  const WelchResult r = welch_compare(a, b, o);
  std::map<std::pair<int, int>, WelchPixel> by_pixel;
  for (const WelchPixel& p : r.worst) by_pixel[{p.x, p.y}] = p;
  ASSERT_EQ(by_pixel.size(), std::size(kScipyWelch));
  for (const WelchFact& f : kScipyWelch) {
    SCOPED_TRACE(std::to_string(f.x) + "," + std::to_string(f.y));
    const WelchPixel& p = by_pixel.at({f.x, f.y});
    EXPECT_NEAR(p.t, f.t, 1e-12 * std::max(1.0, std::abs(f.t)));
    EXPECT_NEAR(p.p, f.p, 1e-9 * std::max(1e-3, f.p));
  }
}

}  // namespace
}  // namespace reyes
