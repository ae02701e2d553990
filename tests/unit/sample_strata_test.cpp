// The rasterizers test only the samples of the strata a bound meets (stratum_low/high,
// strata_meeting): checked here against what they stand for. The bounds hold every offset
// stratum_offset gives, at the jitter's extremes and across it; strata_meeting equals a search
// of every stratum; and rasterize_micropolygon covers exactly the samples that testing every
// sample of every pixel its triangles touch covers, with the same depths and weights.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "reyes/core/rasterize.h"
#include "reyes/core/sampler.h"

namespace reyes {
namespace {

// The largest jitter unit_float gives, and a float just below 1 (the jitter's open end).
constexpr float kLargestJitter = float((1u << 24) - 1) / 16777216.0f;

TEST(SampleStrata, BoundsHoldEveryOffsetOfTheStratum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int n : {1,  2,  3,  4,   5,   6,   7,   8,   9,   11,  13,  16,  17,   31,
                32, 33, 64, 100, 127, 128, 129, 200, 255, 256, 257, 300, 1000, 65536}) {
    const int columns = n <= 1024 ? n : 16;  // (large n: the first strata)
    for (int c = 0; c < columns; ++c) {
      const int32_t lo = stratum_low(n, c), hi = stratum_high(n, c);
      ASSERT_LE(lo, hi) << n << " " << c;
      std::vector<float> jitters = {0.0f, 0.5f, kLargestJitter, std::nextafter(1.0f, 0.0f)};
      for (int i = 0; i < 64; ++i) jitters.push_back(unit(rng));
      for (float j : jitters) {
        const int32_t o = stratum_offset(n, c, j);
        ASSERT_GE(o, lo) << "n " << n << " stratum " << c << " jitter " << j;
        ASSERT_LE(o, hi) << "n " << n << " stratum " << c << " jitter " << j;
      }
    }
  }
}

TEST(SampleStrata, BoundsAreAttainedForStrataOfWholeUnits) {
  // For strata that divide the pixel evenly both bounds are offsets a jitter gives (stratum 0's
  // high bound is one unit loose, the others are exact): no sample is tested for a bound only a
  // neighbouring stratum meets. The largest jitter rounds c + j up to c + 1 for c >= 1, one unit
  // into the next stratum (the last stratum's is clamped); 0 + j is exact.
  for (int n : {1, 2, 4, 8, 16, 32, 64, 128, 256}) {
    const int w = kSubpixel / n;
    for (int c = 0; c < n; ++c) {
      EXPECT_EQ(stratum_low(n, c), c * w);
      EXPECT_EQ(stratum_high(n, c), c + 1 < n ? c * w + w : kSubpixel - 1);
      EXPECT_EQ(stratum_offset(n, c, 0.0f), stratum_low(n, c)) << n << " " << c;
      EXPECT_EQ(stratum_offset(n, c, kLargestJitter) + (c == 0 && n > 1 ? 1 : 0),
                stratum_high(n, c))
          << n << " " << c;
    }
  }
}

TEST(SampleStrata, MeetingStrataAreThoseWhoseBoundsMeetTheRange) {
  std::mt19937 rng(11);
  for (int n = 1; n <= 300; ++n) {
    for (int i = 0; i < 200; ++i) {
      // (ranges that meet the pixel, as a bound that touches it does)
      int64_t lo = int64_t(rng() % 326) - 70, hi = std::max<int64_t>(lo, 0) + int64_t(rng() % 300);
      if (i == 0) lo = hi = 0;
      if (i == 1) lo = hi = kSubpixel - 1;
      const StratumSpan span = strata_meeting(n, lo, hi);
      const int64_t clo = std::max<int64_t>(lo, 0), chi = std::min<int64_t>(hi, kSubpixel - 1);
      int first = n, last = -1;
      for (int c = 0; c < n; ++c)
        if (stratum_high(n, c) >= clo && stratum_low(n, c) <= chi) {
          first = std::min(first, c);
          last = c;
        }
      ASSERT_EQ(span.c0, first) << "n " << n << " range [" << lo << ", " << hi << "]";
      ASSERT_EQ(span.c1, last) << "n " << n << " range [" << lo << ", " << hi << "]";
    }
  }
}

TEST(SampleStrata, StratumBoxesPackIntoOneWord) {
  for (int nx = 1; nx <= 16; ++nx)
    for (int ny = 1; ny <= 16; ++ny) {
      SamplerParams p;
      p.strata_x = nx, p.strata_y = ny;
      for (int s = 0; s < p.spp(); ++s) {
        const StratumBox b = stratum_box(p, s);
        ASSERT_EQ(b.lo_x, stratum_low(nx, s % nx));
        ASSERT_EQ(b.hi_x, stratum_high(nx, s % nx));
        ASSERT_EQ(b.lo_y, stratum_low(ny, s / nx));
        ASSERT_EQ(b.hi_y, stratum_high(ny, s / nx));
        const StratumBox u = unpack_stratum_box(pack_stratum_box(b));
        ASSERT_EQ(std::tie(u.lo_x, u.hi_x, u.lo_y, u.hi_y),
                  std::tie(b.lo_x, b.hi_x, b.lo_y, b.hi_y))
            << nx << "x" << ny << " sample " << s;
      }
    }
}

using Visits = std::map<std::tuple<uint32_t, int>, std::tuple<float, float, float, float, float>>;

// Every (sample, call) a micropolygon covers, with depth and weights.
Visits covered_by_rasterizer(const RasterTarget& t, const RasterVertex<float> c[4], bool cull,
                             bool flip, uint32_t& tested) {
  Visits v;
  std::map<uint32_t, int> calls;
  auto visit = [&](uint32_t i, float z, const float* w) {
    v[{i, calls[i]++}] = {z, w[0], w[1], w[2], w[3]};
  };
  tested = rasterize_micropolygon(t, c, cull, flip, visit);
  return v;
}

// The same by testing every sample of every pixel the corners' bound touches, one at a time.
Visits covered_by_every_sample(const RasterTarget& t, const RasterVertex<float> c[4], bool cull,
                               bool flip, uint32_t& candidates) {
  Visits v;
  int64_t x0 = c[0].p.x, x1 = x0, y0 = c[0].p.y, y1 = y0;
  for (int q = 1; q < 4; ++q) {
    x0 = std::min(x0, c[q].p.x), x1 = std::max(x1, c[q].p.x);
    y0 = std::min(y0, c[q].p.y), y1 = std::max(y1, c[q].p.y);
  }
  const int spp = t.sampler.spp();
  candidates = 0;
  for (int64_t py = std::max<int64_t>(0, floor_div_subpixel(y0));
       py <= std::min<int64_t>(t.height - 1, floor_div_subpixel(y1)); ++py)
    for (int64_t px = std::max<int64_t>(0, floor_div_subpixel(x0));
         px <= std::min<int64_t>(t.width - 1, floor_div_subpixel(x1)); ++px)
      for (int s = 0; s < spp; ++s) {
        int32_t sx, sy;
        sample_position(t.sampler, int(px), int(py), s, sx, sy);
        const uint32_t i = window_sample_index(t, px, py, s);
        int call = 0;
        auto visit = [&](float z, const float* w) { v[{i, call++}] = {z, w[0], w[1], w[2], w[3]}; };
        rasterize_micropolygon_sample(t, c, cull, flip, px, py, sx, sy, visit);
        ++candidates;
      }
  return v;
}

TEST(SampleStrata, RasterizerCoversWhatTestingEverySampleCovers) {
  struct Strata {
    int x, y;
  };
  std::mt19937 rng(5);
  uint64_t tested_total = 0, candidates_total = 0, covered = 0;
  for (Strata st : {Strata{1, 1}, Strata{2, 2}, Strata{3, 4}, Strata{4, 4}, Strata{5, 3},
                    Strata{16, 16}, Strata{300, 1}}) {
    RasterTarget t;
    t.width = 24, t.height = 20;
    t.sampler.strata_x = st.x, t.sampler.strata_y = st.y;
    t.near_clip = 1e-3f, t.far_clip = 1e30f;
    t.rasterizer = Rasterizer::kBoundingBox;
    for (int i = 0; i < 300; ++i) {
      // Micropolygons from a tenth of a pixel to four pixels across, some off the image's edge,
      // some folded (corners out of order), both windings and facings.
      const float size = i % 3 == 0 ? 0.1f : i % 3 == 1 ? 1.0f : 4.0f;
      std::uniform_real_distribution<float> at(-2.0f, 26.0f), off(-size, size);
      const float cx = at(rng), cy = at(rng);
      RasterVertex<float> c[4];
      for (int q = 0; q < 4; ++q) {
        c[q].p.x = int64_t(std::lround((cx + off(rng)) * kSubpixel));
        c[q].p.y = int64_t(std::lround((cy + off(rng)) * kSubpixel));
        c[q].z = 1.0f + float(q) * 0.25f;
        c[q].valid = true;
      }
      const bool cull = i % 4 == 1, flip = i % 5 == 2;
      uint32_t tested = 0, candidates = 0;
      const Visits fast = covered_by_rasterizer(t, c, cull, flip, tested);
      const Visits all = covered_by_every_sample(t, c, cull, flip, candidates);
      ASSERT_EQ(fast, all) << "strata " << st.x << "x" << st.y << ", micropolygon " << i;
      // Each sample is tested once for both triangles.
      ASSERT_LE(tested, candidates) << "strata " << st.x << "x" << st.y << ", micropolygon " << i;
      tested_total += tested, candidates_total += candidates, covered += all.size();
    }
  }
  EXPECT_GT(covered, 1000u);  // the micropolygons are on the image and cover samples
  // Testing only the strata the bound meets tests fewer samples than the pixels hold.
  EXPECT_LT(tested_total, candidates_total) << tested_total << " of " << candidates_total;
}

}  // namespace
}  // namespace reyes
