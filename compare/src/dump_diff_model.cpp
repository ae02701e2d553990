// dump-diff under the forward error model (docs/verification.md section 7): grids and samples
// of two implementations whose arithmetic differs, each difference judged against the sum of
// both sides' bounds (error_bounds.h). Float against double it is the containment check: the
// double render stands for the exact result, and a float error beyond its bound is a bug in the
// bound.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dump_diff_internal.h"
#include "reyes/core/float_error.h"
#include "reyes/core/grid.h"

namespace reyes::dump_diff_detail {

namespace {

double angle_between(const Vec3d& a, const Vec3d& b) {
  const double la = length(a), lb = length(b);
  if (!(la > 0) || !(lb > 0)) return la == lb ? 0.0 : 3.141592653589793;
  // atan2 of |a x b| and a.b: accurate for tiny angles too.
  return std::atan2(length(cross(a, b)), dot(a, b));
}

Vec3d vec_at(const std::vector<double>& v, size_t i) {
  return Vec3d(v[i * 3], v[i * 3 + 1], v[i * 3 + 2]);
}

std::string vertex_name(const StageData& d, const GridHeader& h, size_t k) {
  char b[200];
  const size_t vi = h.vertex_offset + k;
  std::snprintf(b, sizeof b, "%s vertex (%zu,%zu) P (%.7g %.7g %.7g)",
                leaf_name(d.leaves[h.leaf_index]).c_str(), k % size_t(h.nu + 1),
                k / size_t(h.nu + 1), d.P[vi * 3], d.P[vi * 3 + 1], d.P[vi * 3 + 2]);
  return b;
}

void count_ill(ModelDiff& m, uint8_t ill, const std::string& where, const DumpBounds& b, size_t v,
               size_t max_examples) {
  ++m.ill_conditioned_vertices;
  for (int bit = 0; bit < 4; ++bit)
    if (ill & (1u << bit)) ++m.ill_by_reason[bit];
  if (m.ill_examples.size() < max_examples) {
    char r[120];
    std::snprintf(r, sizeof r, " at raster (%.1f, %.1f): %s", b.raster_x[v], b.raster_y[v],
                  ill_conditioned_names(ill).c_str());
    m.ill_examples.push_back(where + r);
  }
}

}  // namespace

namespace {

// One pair of dumps being compared vertex by vertex under the model.
struct VertexPair {
  const StageData &a, &b;
  const DumpBounds &ba, &bb;
  const DumpDiffOptions& opt;
  DumpDiffResult& r;
  bool as_float, static_frame;
  int keys;
  size_t vertices_a, vertices_b;
  uint64_t ill_differ = 0;  // ill-conditioned vertices whose N or Ci differ (not gated)
};

// P at every key (and the raster position on static frames): whether any differs, and whether
// any lies beyond its bound.
template <typename Where>
void compare_positions(VertexPair& x, size_t va, size_t vb, const Where& where, bool& differ,
                       bool& beyond) {
  GridStageDiff& g = x.r.grids;
  ModelDiff& m = x.r.model;
  const VertexBound &ea = x.ba.vertex[va], &eb = x.bb.vertex[vb];
  for (int c = 0; c < 3; ++c) {
    const double p = x.a.P[va * 3 + size_t(c)], q = x.b.P[vb * 3 + size_t(c)];
    differ = differ || p != q;
    beyond = note(m.P, std::fabs(p - q), double(ea.P[c]) + double(eb.P[c]), where) || beyond;
    if (!g.mixed_precision && p != q)
      g.max_p_ulps = std::max(g.max_p_ulps, ulp_distance(p, q, x.as_float));
    g.max_p_abs = std::max(g.max_p_abs, std::fabs(p - q));
    for (int key = 1; key < x.keys; ++key) {
      const double pk = x.a.P_later[(size_t(key - 1) * x.vertices_a + va) * 3 + size_t(c)];
      const double qk = x.b.P_later[(size_t(key - 1) * x.vertices_b + vb) * 3 + size_t(c)];
      differ = differ || pk != qk;
      const double bound =
          double(x.ba.later(size_t(key), va, c)) + double(x.bb.later(size_t(key), vb, c));
      beyond = note(m.P_later, std::fabs(pk - qk), bound, where) || beyond;
    }
  }
  if (x.static_frame) {
    const double bound = double(ea.raster) + double(eb.raster);
    note(m.raster, std::fabs(x.ba.raster_x[va] - x.bb.raster_x[vb]), bound, where);
    note(m.raster, std::fabs(x.ba.raster_y[va] - x.bb.raster_y[vb]), bound, where);
  }
}

// One vertex of two matched grids: its parameters exactly, P (every key), N and Ci under the
// model (N and Ci counted, not gated, where a side is ill-conditioned), Oi with the tolerance.
void compare_vertex(VertexPair& x, const GridHeader& ha, const GridHeader& hb, size_t k) {
  GridStageDiff& g = x.r.grids;
  ModelDiff& m = x.r.model;
  const size_t va = ha.vertex_offset + k, vb = hb.vertex_offset + k;
  ++g.vertices_compared;
  ++m.vertices;
  auto where = [&] { return vertex_name(x.a, ha, k); };
  if (x.a.u[va] != x.b.u[vb] || x.a.v[va] != x.b.v[vb]) {
    // Float against double a crack-free edge may be cut at another level (its metric near a
    // threshold): the vertex lies at other parameters and is not comparable.
    if (g.mixed_precision)
      ++m.parameters_differ;
    else
      ++g.uv_differ, add_example(g.examples, x.opt.max_examples, where() + ": u/v differ");
    return;
  }
  const VertexBound &ea = x.ba.vertex[va], &eb = x.bb.vertex[vb];
  const uint8_t ill = ea.ill | eb.ill;
  if (ill) count_ill(m, ill, where(), x.ba, va, x.opt.max_examples);
  bool pd = false, pov = false;
  compare_positions(x, va, vb, where, pd, pov);
  const Vec3d na = vec_at(x.a.N, va), nb = vec_at(x.b.N, vb);
  const bool nd = !(na == nb);
  bool nov = false, cd = false, cov = false;
  if (ill)
    m.N.ill_conditioned += nd;
  else
    nov = note(m.N, angle_between(na, nb), double(ea.normal) + double(eb.normal), where);
  for (int c = 0; c < 3; ++c) {
    const double p = x.a.Ci[va * 3 + size_t(c)], q = x.b.Ci[vb * 3 + size_t(c)];
    cd = cd || p != q;
    g.max_color_abs = std::max(g.max_color_abs, std::fabs(p - q));
    if (ill)
      m.Ci.ill_conditioned += p != q;
    else
      cov = note(m.Ci, std::fabs(p - q), double(ea.Ci[c]) + double(eb.Ci[c]), where) || cov;
    const double oe =
        std::fabs(double(x.a.Oi[va * 3 + size_t(c)]) - double(x.b.Oi[vb * 3 + size_t(c)]));
    if (oe > 0 || std::isnan(oe)) {
      ++g.opacity_differ;
      g.opacity_over += !(oe <= x.opt.color_tolerance);
    }
  }
  if (ill && (nd || cd)) ++x.ill_differ;
  g.p_differ += pd;
  g.p_over += pov;
  g.n_differ += nd;
  g.n_over += nov;
  g.color_differ += cd;
  g.color_over += cov;
  if (pov || nov || cov)
    add_example(g.examples, x.opt.max_examples,
                where() +
                    (pov   ? ": P"
                     : nov ? ": N"
                           : ": Ci") +
                    " beyond its bound");
}

}  // namespace

void diff_grids_model(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                      const std::map<LeafKey, size_t>& kb, const DumpBounds& ba,
                      const DumpBounds& bb, DumpDiffResult& r) {
  GridStageDiff& g = r.grids;
  ModelDiff& m = r.model;
  g.mixed_precision = a.info.precision != b.info.precision;
  m.active = true;
  m.mode = g.mixed_precision ? "containment" : "bound";
  m.normal_threshold = opt.normal_threshold;
  VertexPair x{a,
               b,
               ba,
               bb,
               opt,
               r,
               a.info.precision == "float",
               a.info.motion.count == 1 && !a.info.camera.has_lens(),
               std::min(a.info.motion_slots(), b.info.motion_slots()),
               a.P.size() / 3,
               b.P.size() / 3};
  for (const auto& [ga, gb] : matched_grids(a, b, kb, opt, g)) {
    const GridHeader &ha = a.grids[ga], &hb = b.grids[gb];
    if (ha.nu != hb.nu || ha.nv != hb.nv) continue;
    for (size_t k = 0; k < grid_vertex_count(ha.nu, ha.nv); ++k) compare_vertex(x, ha, hb, k);
  }
  for (ModelQuantity* q : {&m.P, &m.P_later, &m.N, &m.Ci, &m.raster}) finish(*q);
  // Float against double a dice rate may flip where a split metric is within float error of
  // its threshold (the leaves stage explains those): counted, not a failure.
  const bool rates_fail = g.dice_rate_mismatch && !g.mixed_precision;
  if (g.missing_grids || rates_fail || g.flags_mismatch || g.p_over || g.n_over || g.uv_differ ||
      g.color_over || g.opacity_over)
    g.status = DumpDiffStatus::kFail;
  else if (x.ill_differ || g.dice_rate_mismatch)
    g.status = DumpDiffStatus::kExplained;
}

namespace {

// What one sample's comparison found: its category, whether it fails, and whether only an
// ill-conditioned corner's colour differs.
struct SampleVerdict {
  SampleDiffCategory cat = SampleDiffCategory::kEqual;
  bool fail = false, ill_colour = false;
};

// The same winner on both sides: depth and colour within the summed bounds.
template <typename Where>
SampleVerdict same_winner_sample(const SampleDumpRecord& x, const SampleDumpRecord& y,
                                 const SampleBound& ea, const SampleBound& eb, const Where& where,
                                 DumpDiffResult& r) {
  SampleStageDiff& s = r.samples;
  ModelDiff& m = r.model;
  SampleVerdict v;
  const double da = key_depth(x.key), db = key_depth(y.key);
  if (da != db) {
    v.cat = SampleDiffCategory::kDepth;
    ++s.depth_differ;
    s.max_depth_ulps = std::max(s.max_depth_ulps, ulp_distance(da, db, true));
    if (note(m.depth, std::fabs(da - db), ea.depth + eb.depth, where))
      ++s.depth_over, v.fail = true;
  }
  bool color_differs = false, color_beyond = false;
  for (int c = 0; c < 3; ++c) {
    const double e = std::fabs(double(x.color[c]) - double(y.color[c]));
    color_differs = color_differs || e != 0;
    s.max_color_abs = std::max(s.max_color_abs, e);
    if (ea.color_ill || eb.color_ill)
      m.sample_color.ill_conditioned += e != 0;
    else
      color_beyond = note(m.sample_color, e, ea.color[c] + eb.color[c], where) || color_beyond;
  }
  if (color_differs) {
    ++s.color_differ;
    if (v.cat == SampleDiffCategory::kEqual) v.cat = SampleDiffCategory::kColor;
    v.ill_colour = ea.color_ill || eb.color_ill;
  }
  s.color_over += color_beyond;
  v.fail = v.fail || color_beyond;
  return v;
}

}  // namespace

void diff_samples_model(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                        const std::vector<int>& region_a, const std::vector<int>& region_b,
                        const DumpBounds& ba, const DumpBounds& bb, DumpDiffResult& r) {
  SampleStageDiff& s = r.samples;
  ModelDiff& m = r.model;
  if (!start_sample_stage(a, b, opt, r)) return;
  const SampleBounder sa(a, ba, bb.u), sb(b, bb, ba.u);
  // -1: the winner's leaf is matched (the model decides); 0/1: in a divergent region that is
  // unexplained / explained.
  auto region_state = [&](const StageData& d, const std::vector<int>& region, uint32_t grid) {
    if (grid >= d.grids.size()) return 0;
    const int reg = region[d.grids[grid].leaf_index];
    return reg < 0 ? -1 : r.leaves.regions[size_t(reg)].explained ? 1 : 0;
  };
  uint64_t ill_differ = 0;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const SampleDumpRecord &x = a.samples[i], &y = b.samples[i];
    const bool hx = x.key != kEmptyKey, hy = y.key != kEmptyKey;
    if (!hx && !hy) continue;
    const int state = std::min(hx ? region_state(a, region_a, x.grid) : -1,
                               hy ? region_state(b, region_b, y.grid) : -1);
    const bool same_winner = hx && hy &&
                             key_of(a.leaves[a.grids[x.grid].leaf_index]) ==
                                 key_of(b.leaves[b.grids[y.grid].leaf_index]) &&
                             x.mp == y.mp;
    auto where = [&] {
      char buf[80];
      const size_t p = i / size_t(r.spp);
      std::snprintf(buf, sizeof buf, "pixel (%zu,%zu) sample %zu", p % size_t(r.width),
                    p / size_t(r.width), i % size_t(r.spp));
      return std::string(buf);
    };
    SampleVerdict v;
    if (state >= 0 && (hx != hy || !same_winner || x.key != y.key)) {
      // A winner from a divergent region: the region's own verdict decides.
      v.cat = hx != hy ? SampleDiffCategory::kCoverage : SampleDiffCategory::kWinner;
      (hx != hy ? (hx ? s.coverage_a_only : s.coverage_b_only) : s.winner_differ)++;
      v.fail = state == 0;
    } else if (hx != hy) {
      // Covered on one side only: explained when the covering winner's coverage may change.
      v.cat = SampleDiffCategory::kCoverage;
      (hx ? s.coverage_a_only : s.coverage_b_only)++;
      v.fail = !(hx ? sa.bound(i) : sb.bound(i)).coverage_unstable;
      m.coverage_by_snap += !v.fail;
    } else if (!same_winner) {
      // Explained when the depths lie within their bounds of each other, or the nearer
      // winner's coverage may change.
      v.cat = SampleDiffCategory::kWinner;
      ++s.winner_differ;
      const SampleBound ea = sa.bound(i), eb = sb.bound(i);
      const double da = key_depth(x.key), db = key_depth(y.key);
      if (std::fabs(da - db) <= ea.depth + eb.depth)
        ++m.winner_by_depth;
      else if ((da < db ? ea : eb).coverage_unstable)
        ++m.winner_by_coverage;
      else
        v.fail = true;
    } else if (uint32_t(x.key) != uint32_t(y.key)) {
      v.cat = SampleDiffCategory::kWinner;
      ++s.id_differ;
      v.fail = true;
    } else {
      v = same_winner_sample(x, y, sa.bound(i), sb.bound(i), where, r);
    }
    ill_differ += v.ill_colour;
    if (v.cat == SampleDiffCategory::kEqual) continue;
    if (v.fail) ++m.unexplained;
    // Within the model's bounds a difference is accounted for: counted, not a finding.
    record_sample(r, opt, i, v.cat, v.fail, !v.fail && state < 0);
  }
  for (ModelQuantity* q : {&m.depth, &m.sample_color}) finish(*q);
  if (s.failed)
    s.status = DumpDiffStatus::kFail;
  else if (ill_differ || s.explained)
    s.status = DumpDiffStatus::kExplained;
}

}  // namespace reyes::dump_diff_detail
