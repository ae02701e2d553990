// Stage-by-stage comparison of two dumps. See dump_diff.h and docs/verification.md.
#include "reyes/compare/dump_diff.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "dump_diff_internal.h"
#include "reyes/core/records.h"

namespace reyes {

using namespace dump_diff_detail;

const char* dump_diff_status_name(DumpDiffStatus s) {
  switch (s) {
    case DumpDiffStatus::kEqual:
      return "equal";
    case DumpDiffStatus::kExplained:
      return "explained";
    default:
      return "fail";
  }
}

int64_t ulp_distance(double a, double b, bool as_float) {
  if (a == b) return 0;
  if (std::isnan(a) || std::isnan(b)) return INT64_MAX;
  if (as_float) {
    auto ord = [](float f) {
      int32_t i;
      std::memcpy(&i, &f, 4);
      return i < 0 ? int64_t(INT32_MIN) - int64_t(i) : int64_t(i);
    };
    return std::llabs(ord(float(a)) - ord(float(b)));
  }
  auto ord = [](double d) {
    int64_t i;
    std::memcpy(&i, &d, 8);
    return i < 0 ? INT64_MIN - i : i;
  };
  const int64_t x = ord(a), y = ord(b);
  const __int128 diff = __int128(x) - __int128(y);
  const __int128 ad = diff < 0 ? -diff : diff;
  return ad > __int128(INT64_MAX) ? INT64_MAX : int64_t(ad);
}

namespace {

double area(const LeafRecord& l) {
  return double(l.u1 - l.u0) * double(l.v1 - l.v0);
}
bool overlap(const LeafRecord& a, const LeafRecord& b) {
  return a.prim_id == b.prim_id && a.u0 < b.u1 && b.u0 < a.u1 && a.v0 < b.v1 && b.v0 < a.v1;
}
bool contains(const LeafRecord& outer, const LeafRecord& inner) {
  return outer.prim_id == inner.prim_id && outer.u0 <= inner.u0 && inner.u1 <= outer.u1 &&
         outer.v0 <= inner.v0 && inner.v1 <= outer.v1 &&
         (outer.u0 != inner.u0 || outer.u1 != inner.u1 || outer.v0 != inner.v0 ||
          outer.v1 != inner.v1);
}

const char* outcome_name(uint8_t o) {
  switch (LeafOutcome(o)) {
    case LeafOutcome::kDiced:
      return "diced";
    case LeafOutcome::kCulledFrustum:
      return "culled (frustum)";
    case LeafOutcome::kCulledBackface:
      return "culled (backface)";
    case LeafOutcome::kEyeSplitDropped:
      return "eye-split dropped";
  }
  return "?";
}

// Was the decision taken at leaf `l` (to stop splitting here) within float error of flipping?
bool decision_near_threshold(const LeafRecord& l, int grid_size, double rel, std::string& why) {
  const double mu = l.metric_u, mv = l.metric_v;
  if (l.outcome == uint8_t(LeafOutcome::kDiced)) {
    if (l.forced) {
      why = "forced dice at the depth limit on one side";
      return false;
    }
    // ceil() of each metric, perturbed by the relative float error.
    bool any_split = false, any_dice = false;
    for (double fu : {1 - rel, 1.0, 1 + rel})
      for (double fv : {1 - rel, 1.0, 1 + rel}) {
        const int64_t nu = std::max<int64_t>(1, int64_t(std::ceil(mu * fu)));
        const int64_t nv = std::max<int64_t>(1, int64_t(std::ceil(mv * fv)));
        (nu * nv <= grid_size ? any_dice : any_split) = true;
      }
    if (any_dice && any_split) {
      char b[200];
      std::snprintf(b, sizeof b,
                    "dice decision within float error: metrics %.9g x %.9g, ceil product vs "
                    "grid size %d flips within relative %g",
                    mu, mv, grid_size, rel);
      why = b;
      return true;
    }
    char b[200];
    std::snprintf(b, sizeof b,
                  "metrics %.9g x %.9g give %lld x %lld micropolygons against grid size %d: not "
                  "near the threshold",
                  mu, mv, (long long)std::max<int64_t>(1, int64_t(std::ceil(mu))),
                  (long long)std::max<int64_t>(1, int64_t(std::ceil(mv))), grid_size);
    why = b;
    return false;
  }
  why = std::string("stopped as ") + outcome_name(l.outcome) +
        " on one side and split on the other; the bound that decided it is not in the dump";
  return false;
}

struct UnionFind {
  std::vector<size_t> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), size_t(0)); }
  size_t find(size_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(size_t a, size_t b) { p[find(a)] = find(b); }
};

// A leaf one dump has and the other does not.
struct DivergentLeaf {
  int side;  // 0: only in A, 1: only in B
  size_t index;
};

// The two dumps, to look a divergent leaf up in its own.
struct LeafSides {
  const StageData &a, &b;
  const StageData& dump(const DivergentLeaf& d) const { return d.side == 0 ? a : b; }
  const LeafRecord& operator()(const DivergentLeaf& d) const { return dump(d).leaves[d.index]; }
};

// A leaf both dumps have: a different outcome, or the same leaf reached by another path, diced
// at another rate or forced on one side, fails; a different metric is only counted.
void compare_matched_leaf(const LeafRecord& la, const LeafRecord& lb, const DumpDiffOptions& opt,
                          LeafStageDiff& s) {
  ++s.matched;
  if (la.outcome != lb.outcome) {
    ++s.outcome_mismatch;
    if (s.examples.size() < opt.max_examples)
      s.examples.push_back(leaf_name(la) + ": outcome " + outcome_name(la.outcome) + " vs " +
                           outcome_name(lb.outcome));
  } else if (la.depth != lb.depth || la.eye_splits != lb.eye_splits || la.nu != lb.nu ||
             la.nv != lb.nv || la.forced != lb.forced) {
    ++s.field_mismatch;
    if (s.examples.size() < opt.max_examples) {
      char b[200];
      std::snprintf(b, sizeof b,
                    ": depth %u vs %u, eye splits %u vs %u, dice rate %ux%u vs %ux%u, forced %u "
                    "vs %u",
                    unsigned(la.depth), unsigned(lb.depth), unsigned(la.eye_splits),
                    unsigned(lb.eye_splits), unsigned(la.nu), unsigned(la.nv), unsigned(lb.nu),
                    unsigned(lb.nv), unsigned(la.forced), unsigned(lb.forced));
      s.examples.push_back(leaf_name(la) + b);
    }
  }
  if (float_bits(la.metric_u) != float_bits(lb.metric_u) ||
      float_bits(la.metric_v) != float_bits(lb.metric_v))
    ++s.metric_differences;
}

// Compares the leaves both dumps have; returns the others, A's first, each side in dump order.
std::vector<DivergentLeaf> match_leaves(const StageData& a, const StageData& b,
                                        const std::map<LeafKey, size_t>& ka,
                                        const std::map<LeafKey, size_t>& kb,
                                        const DumpDiffOptions& opt, LeafStageDiff& s) {
  std::vector<DivergentLeaf> div;
  for (size_t i = 0; i < a.leaves.size(); ++i) {
    auto it = kb.find(key_of(a.leaves[i]));
    if (it == kb.end())
      div.push_back({0, i});
    else
      compare_matched_leaf(a.leaves[i], b.leaves[it->second], opt, s);
  }
  for (size_t i = 0; i < b.leaves.size(); ++i)
    if (!ka.count(key_of(b.leaves[i]))) div.push_back({1, i});
  s.only_a = 0;
  s.only_b = 0;
  for (const DivergentLeaf& d : div) (d.side == 0 ? s.only_a : s.only_b)++;
  return div;
}

// Connected components of overlapping divergent leaves, as indices into `div`. Sorting `div` by
// primitive, then u0, lets a sweep stop at the first leaf past one's u range.
std::vector<std::vector<size_t>> overlapping_groups(std::vector<DivergentLeaf>& div,
                                                    const LeafSides& rec) {
  std::sort(div.begin(), div.end(), [&](const DivergentLeaf& x, const DivergentLeaf& y) {
    const LeafRecord &p = rec(x), &q = rec(y);
    return p.prim_id != q.prim_id ? p.prim_id < q.prim_id : p.u0 < q.u0;
  });
  UnionFind uf(div.size());
  for (size_t i = 0; i < div.size(); ++i)
    for (size_t j = i + 1; j < div.size(); ++j) {
      const LeafRecord &p = rec(div[i]), &q = rec(div[j]);
      if (q.prim_id != p.prim_id || q.u0 >= p.u1) break;
      if (overlap(p, q)) uf.unite(i, j);
    }
  std::map<size_t, std::vector<size_t>> comps;
  for (size_t i = 0; i < div.size(); ++i) comps[uf.find(i)].push_back(i);
  std::vector<std::vector<size_t>> groups;
  for (auto& component : comps) groups.push_back(std::move(component.second));
  return groups;
}

// The uv box of a group and the area each side covers in it.
LeafRegion region_extent(const std::vector<size_t>& members, const std::vector<DivergentLeaf>& div,
                         const LeafSides& rec) {
  LeafRegion reg;
  reg.prim_id = rec(div[members[0]]).prim_id;
  for (size_t m : members) {
    const LeafRecord& l = rec(div[m]);
    reg.u0 = std::min(reg.u0, l.u0);
    reg.u1 = std::max(reg.u1, l.u1);
    reg.v0 = std::min(reg.v0, l.v0);
    reg.v1 = std::max(reg.v1, l.v1);
    if (div[m].side == 0) {
      reg.area_a += area(l);
      ++reg.leaves_a;
    } else {
      reg.area_b += area(l);
      ++reg.leaves_b;
    }
  }
  return reg;
}

// Roots: leaves of one side that contain leaves of the other (where one side stopped and the
// other went on splitting). The region is explained when every root's decision was within
// float error of its threshold; the reason names the last failing root (else the first root).
void explain_by_roots(const std::vector<size_t>& members, const std::vector<DivergentLeaf>& div,
                      const LeafSides& rec, const DumpDiffOptions& opt, LeafRegion& reg) {
  bool all = true;
  int roots = 0;
  std::string why_all;
  for (size_t m : members) {
    const LeafRecord& l = rec(div[m]);
    bool is_root = false;
    for (size_t o : members)
      if (div[o].side != div[m].side && contains(l, rec(div[o]))) is_root = true;
    if (!is_root) continue;
    ++roots;
    std::string why;
    const bool ok =
        decision_near_threshold(l, rec.dump(div[m]).info.grid_size, opt.threshold_relative, why);
    all = all && ok;
    if (why_all.empty() || !ok)
      why_all = std::string(div[m].side == 0 ? "A " : "B ") + leaf_name(l) + ": " + why;
  }
  if (roots == 0) {
    all = false;
    why_all =
        "the two sides split the same patch in different directions; the parent's "
        "metrics are not in the dump";
  }
  reg.explained = all;
  reg.reason = why_all;
}

// A split decision only redistributes a patch's uv area: a region whose sides cover different
// areas lost or duplicated leaves.
void explain_region(const std::vector<size_t>& members, const std::vector<DivergentLeaf>& div,
                    const LeafSides& rec, const DumpDiffOptions& opt, LeafRegion& reg) {
  if (reg.area_a == reg.area_b) {
    explain_by_roots(members, div, rec, opt, reg);
    return;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "uv area differs: %.9g in A (%d leaves) vs %.9g in B (%d leaves): leaves "
                "lost or duplicated, not a split decision",
                reg.area_a, reg.leaves_a, reg.area_b, reg.leaves_b);
  reg.reason = buf;
  reg.explained = false;
}

// Leaves by key; divergent leaves grouped into regions of overlapping uv, each explained (a
// split decision within float error) or not. `ka`/`kb` get each dump's leaf index by key,
// `region_of_a/b` each leaf's region (-1: matched).
void diff_leaves(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                 DumpDiffResult& r, std::map<LeafKey, size_t>& ka, std::map<LeafKey, size_t>& kb,
                 std::vector<int>& region_of_a, std::vector<int>& region_of_b) {
  LeafStageDiff& s = r.leaves;
  s.leaves_a = a.leaves.size();
  s.leaves_b = b.leaves.size();
  for (size_t i = 0; i < a.leaves.size(); ++i) ka[key_of(a.leaves[i])] = i;
  for (size_t i = 0; i < b.leaves.size(); ++i) kb[key_of(b.leaves[i])] = i;
  std::vector<DivergentLeaf> div = match_leaves(a, b, ka, kb, opt, s);
  const LeafSides rec{a, b};
  region_of_a.assign(a.leaves.size(), -1);
  region_of_b.assign(b.leaves.size(), -1);
  for (const std::vector<size_t>& members : overlapping_groups(div, rec)) {
    LeafRegion reg = region_extent(members, div, rec);
    explain_region(members, div, rec, opt, reg);
    const int id = int(s.regions.size());
    for (size_t m : members) (div[m].side == 0 ? region_of_a : region_of_b)[div[m].index] = id;
    (reg.explained ? s.regions_explained : s.regions_failed)++;
    s.regions.push_back(reg);
  }
  if (s.regions_failed || s.outcome_mismatch || s.field_mismatch)
    s.status = DumpDiffStatus::kFail;
  else if (!s.regions.empty())
    s.status = DumpDiffStatus::kExplained;
}

}  // namespace

namespace {

// FrameInfo fields that differ between the dumps, as notes.
void diff_info(const FrameInfo& ia, const FrameInfo& ib, DumpDiffResult& r) {
  auto note = [&](bool differ, const std::string& what) {
    if (differ) r.info_differences.push_back(what);
  };
  note(ia.backend != ib.backend, "backend " + ia.backend + " vs " + ib.backend);
  note(ia.precision != ib.precision, "precision " + ia.precision + " vs " + ib.precision);
  note(ia.arithmetic != ib.arithmetic, "arithmetic " + ia.arithmetic + " vs " + ib.arithmetic);
  note(ia.width != ib.width || ia.height != ib.height, "resolution differs");
  note(ia.sampler.strata_x != ib.sampler.strata_x || ia.sampler.strata_y != ib.sampler.strata_y ||
           ia.sampler.seed != ib.sampler.seed || ia.sampler.jitter != ib.sampler.jitter ||
           ia.sampler.time_lens != ib.sampler.time_lens ||
           ia.sampler.repeat_tile != ib.sampler.repeat_tile,
       "sampler differs");
  note(ia.rasterizer != ib.rasterizer, "rasterizer differs");
  note(ia.shading_rate != ib.shading_rate || ia.grid_size != ib.grid_size ||
           ia.eye_split_limit != ib.eye_split_limit ||
           ia.crack_free_dicing != ib.crack_free_dicing || ia.displacement != ib.displacement,
       "shading rate, grid size, eye-split limit, dicing or displacement differs");
  bool motion_differs = ia.motion.count != ib.motion.count;
  for (int k = 0; k < ia.motion.count && !motion_differs; ++k)
    motion_differs = ia.motion.time[k] != ib.motion.time[k];
  note(motion_differs, "motion keys differ");
  note(ia.camera.lens_radius != ib.camera.lens_radius ||
           ia.camera.focal_distance != ib.camera.focal_distance,
       "lens differs");
  const CameraT<double>&ca = ia.camera, &cb = ib.camera;
  note(ca.xres != cb.xres || ca.yres != cb.yres || ca.projection != cb.projection ||
           ca.inv_tan_half_fov != cb.inv_tan_half_fov || ca.screen_left != cb.screen_left ||
           ca.screen_right != cb.screen_right || ca.screen_bottom != cb.screen_bottom ||
           ca.screen_top != cb.screen_top || ca.near_clip != cb.near_clip ||
           ca.far_clip != cb.far_clip,
       "camera differs (projection, field of view, screen window or clipping)");
}

}  // namespace

std::vector<std::pair<size_t, size_t>> dump_diff_detail::matched_grids(
    const StageData& a, const StageData& b, const std::map<LeafKey, size_t>& kb,
    const DumpDiffOptions& opt, GridStageDiff& g) {
  std::vector<int64_t> grid_of_leaf_a(a.leaves.size(), -1), grid_of_leaf_b(b.leaves.size(), -1);
  for (size_t i = 0; i < a.grids.size(); ++i) grid_of_leaf_a[a.grids[i].leaf_index] = int64_t(i);
  for (size_t i = 0; i < b.grids.size(); ++i) grid_of_leaf_b[b.grids[i].leaf_index] = int64_t(i);
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t la = 0; la < a.leaves.size(); ++la) {
    auto it = kb.find(key_of(a.leaves[la]));
    if (it == kb.end()) continue;
    const int64_t ga = grid_of_leaf_a[la], gb = grid_of_leaf_b[it->second];
    if (ga < 0 && gb < 0) continue;
    if (ga < 0 || gb < 0) {
      ++g.missing_grids;
      add_example(g.examples, opt.max_examples,
                  leaf_name(a.leaves[la]) + ": grid in " + (ga < 0 ? "B" : "A") + " only");
      continue;
    }
    const GridHeader &ha = a.grids[size_t(ga)], &hb = b.grids[size_t(gb)];
    ++g.grids_compared;
    if (ha.flags != hb.flags) {
      ++g.flags_mismatch;
      add_example(g.examples, opt.max_examples,
                  leaf_name(a.leaves[la]) + ": grid flags (Sides 1, flipped normal) " +
                      std::to_string(ha.flags) + " vs " + std::to_string(hb.flags));
    }
    if (ha.nu != hb.nu || ha.nv != hb.nv) {
      ++g.dice_rate_mismatch;
      add_example(g.examples, opt.max_examples,
                  leaf_name(a.leaves[la]) + ": dice rate " + std::to_string(ha.nu) + "x" +
                      std::to_string(ha.nv) + " vs " + std::to_string(hb.nu) + "x" +
                      std::to_string(hb.nv));
    }
    out.emplace_back(size_t(ga), size_t(gb));
  }
  return out;
}

namespace {

// What differs at one vertex, and what differs beyond its limit.
struct VertexDiff {
  bool p = false, n = false, p_over = false, n_over = false;  // P at every key, and N
  bool color = false, color_over = false, opacity = false, opacity_over = false;
  bool uv = false;
};

// Component c of P and N, and of P at each later motion key both dumps have (compared like P):
// ULPs at one precision; across precisions, relative to the vector's size (a component near 0
// would exaggerate it).
void compare_geometry_component(const StageData& a, const StageData& b, size_t va, size_t vb, int c,
                                int compared_keys, bool as_float, const DumpDiffOptions& opt,
                                GridStageDiff& g, VertexDiff& vd) {
  // which: 0 P, 1 N, 2.. P at the later motion keys.
  for (int which = 0; which < 1 + compared_keys; ++which) {
    const double x = vertex_value(a, which, va, c);
    const double y = vertex_value(b, which, vb, c);
    if (x == y) continue;
    const double abs_err = std::fabs(x - y);
    const double mag = std::max({std::fabs(vertex_value(a, which, va, 0)),
                                 std::fabs(vertex_value(a, which, va, 1)),
                                 std::fabs(vertex_value(a, which, va, 2)), 1e-30});
    const double rel = abs_err / mag;
    bool over;
    if (g.mixed_precision) {
      over = !(rel <= opt.mixed_precision_relative);
    } else {
      const int64_t u = ulp_distance(x, y, as_float);
      over = u > opt.max_ulps;
      int64_t& max_ulps = which != 1 ? g.max_p_ulps : g.max_n_ulps;
      max_ulps = std::max(max_ulps, u);
    }
    if (which != 1) {
      vd.p = true;
      vd.p_over = vd.p_over || over;
      g.max_p_abs = std::max(g.max_p_abs, abs_err);
      g.max_p_rel = std::max(g.max_p_rel, rel);
    } else {
      vd.n = true;
      vd.n_over = vd.n_over || over;
      g.max_n_abs = std::max(g.max_n_abs, abs_err);
      g.max_n_rel = std::max(g.max_n_rel, rel);
    }
  }
}

// Component c of Oi and Ci, against the absolute colour tolerance; a NaN differs beyond it.
void compare_shading_component(const StageData& a, const StageData& b, size_t va, size_t vb, int c,
                               const DumpDiffOptions& opt, GridStageDiff& g, VertexDiff& vd) {
  const size_t ia = va * 3 + size_t(c), ib = vb * 3 + size_t(c);
  const double oe = std::fabs(double(a.Oi[ia]) - double(b.Oi[ib]));
  if (oe > 0 || std::isnan(oe)) {
    vd.opacity = true;
    vd.opacity_over = vd.opacity_over || !(oe <= opt.color_tolerance);
  }
  const double ce = std::fabs(double(a.Ci[ia]) - double(b.Ci[ib]));
  if (ce > 0 || std::isnan(ce)) {
    vd.color = true;
    g.max_color_abs = std::max(g.max_color_abs, std::isnan(ce) ? INFINITY : ce);
    // Float vs double: shading differences follow the geometry's (informational).
    if (!(ce <= opt.color_tolerance) && !g.mixed_precision) vd.color_over = true;
  }
}

void count_vertex(const VertexDiff& vd, GridStageDiff& g) {
  g.p_differ += vd.p;
  g.n_differ += vd.n;
  g.p_over += vd.p_over;
  g.n_over += g.mixed_precision ? 0 : vd.n_over;  // float vs double N: informational
  g.uv_differ += vd.uv;
  g.color_differ += vd.color;
  g.color_over += vd.color_over;
  g.opacity_differ += vd.opacity;
  g.opacity_over += vd.opacity_over;
}

std::string vertex_example(const StageData& a, const StageData& b, const GridHeader& ha, size_t k,
                           size_t va, size_t vb, const VertexDiff& vd) {
  char buf[300];
  const int i = int(k % size_t(ha.nu + 1)), j = int(k / size_t(ha.nu + 1));
  std::snprintf(buf, sizeof buf, "%s vertex (%d,%d): P (%.9g %.9g %.9g) vs (%.9g %.9g %.9g)%s%s%s",
                leaf_name(a.leaves[ha.leaf_index]).c_str(), i, j, a.P[va * 3], a.P[va * 3 + 1],
                a.P[va * 3 + 2], b.P[vb * 3], b.P[vb * 3 + 1], b.P[vb * 3 + 2],
                vd.n ? ", N differs" : "", vd.uv ? ", u/v differ" : "",
                vd.color_over     ? ", Ci beyond tolerance"
                : vd.opacity_over ? ", Oi beyond tolerance"
                                  : "");
  return buf;
}

// Every vertex of two grids of one dice rate; marks both grids as differing (within tolerance)
// when any vertex's geometry differs.
void compare_grid_vertices(const StageData& a, const StageData& b, size_t ga, size_t gb,
                           const DumpDiffOptions& opt, GridStageDiff& g, GridMatch& m) {
  const GridHeader &ha = a.grids[ga], &hb = b.grids[gb];
  const bool as_float = a.info.precision == "float";
  const size_t nverts = size_t(ha.nu + 1) * size_t(ha.nv + 1);
  const int compared_keys = std::min(a.info.motion_slots(), b.info.motion_slots());
  for (size_t k = 0; k < nverts; ++k) {
    const size_t va = ha.vertex_offset + k, vb = hb.vertex_offset + k;
    ++g.vertices_compared;
    VertexDiff vd;
    for (int c = 0; c < 3; ++c) {
      compare_geometry_component(a, b, va, vb, c, compared_keys, as_float, opt, g, vd);
      compare_shading_component(a, b, va, vb, c, opt, g, vd);
    }
    vd.uv = a.u[va] != b.u[vb] || a.v[va] != b.v[vb];
    count_vertex(vd, g);
    if (vd.p || vd.n || vd.uv) m.differs_a[ga] = m.differs_b[gb] = 1;
    if ((vd.p || vd.n || vd.uv || vd.color_over || vd.opacity_over) &&
        g.examples.size() < opt.max_examples)
      g.examples.push_back(vertex_example(a, b, ha, k, va, vb, vd));
  }
}

// Geometry that differs at all is surfaced (explained when within max_ulps); colours within
// color_tolerance at the same precision are equal: CUDA's and the host's libm differ by ULPs
// in powf/expf, which is what the tolerance is for. The counts still report them.
void set_grid_status(GridStageDiff& g) {
  if (g.missing_grids || g.dice_rate_mismatch || g.flags_mismatch || g.p_over || g.n_over ||
      g.uv_differ || g.color_over || g.opacity_over)
    g.status = DumpDiffStatus::kFail;
  else if (g.p_differ || g.n_differ || (g.mixed_precision && g.color_differ))
    g.status = DumpDiffStatus::kExplained;
}

// Grids of leaves present in both dumps: dice rates, P, N, u, v (ULPs) and Ci (tolerance).
GridMatch diff_grids(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                     const std::map<LeafKey, size_t>& kb, DumpDiffResult& r) {
  GridStageDiff& g = r.grids;
  g.mixed_precision = a.info.precision != b.info.precision;
  GridMatch m;
  m.differs_a.assign(a.grids.size(), 0);
  m.differs_b.assign(b.grids.size(), 0);
  for (const auto& [ga, gb] : matched_grids(a, b, kb, opt, g)) {
    const GridHeader &ha = a.grids[ga], &hb = b.grids[gb];
    if (ha.flags != hb.flags) m.differs_a[ga] = m.differs_b[gb] = 2;
    // Another dice rate: no vertex corresponds to another.
    if (ha.nu != hb.nu || ha.nv != hb.nv) {
      m.differs_a[ga] = m.differs_b[gb] = 2;
      continue;
    }
    compare_grid_vertices(a, b, ga, gb, opt, g, m);
  }
  set_grid_status(g);
  return m;
}

}  // namespace

bool dump_diff_detail::start_sample_stage(const StageData& a, const StageData& b,
                                          const DumpDiffOptions& opt, DumpDiffResult& r) {
  const FrameInfo &ia = a.info, &ib = b.info;
  SampleStageDiff& s = r.samples;
  if (ia.width != ib.width || ia.height != ib.height || ia.sampler.spp() != ib.sampler.spp() ||
      a.samples.size() != b.samples.size() || ia.sampler.seed != ib.sampler.seed ||
      ia.sampler.jitter != ib.sampler.jitter || ia.sampler.strata_x != ib.sampler.strata_x) {
    s.comparable = false;
    r.incomparable = true;
    s.status = DumpDiffStatus::kFail;
    add_example(s.examples, opt.max_examples,
                "sample buffers differ in size or sample positions (seed, jitter, strata): "
                "not comparable sample by sample (use reyes diff --welch on the images)");
    return false;
  }
  s.samples = a.samples.size();
  const size_t pixels = size_t(r.width) * size_t(r.height);
  r.map_count.assign(pixels, 0);
  r.map_failed.assign(pixels, 0);
  r.map_category.assign(pixels, 0);
  return true;
}

void dump_diff_detail::record_sample(DumpDiffResult& r, const DumpDiffOptions& opt, size_t i,
                                     SampleDiffCategory cat, bool fail, bool tolerated) {
  SampleStageDiff& s = r.samples;
  if (tolerated)
    ++s.within_tolerance;
  else
    (fail ? s.failed : s.explained)++;
  const size_t p = i / size_t(r.spp);
  if (r.map_count[p] < 65535) r.map_count[p]++;
  if (fail && r.map_failed[p] < 65535) r.map_failed[p]++;
  r.map_category[p] = std::max(r.map_category[p], uint8_t(cat));
  if (s.examples.size() < opt.max_examples && (fail || s.examples.size() < opt.max_examples / 2)) {
    static const char* names[] = {"equal", "colour", "depth", "winner", "coverage"};
    char buf[200];
    std::snprintf(buf, sizeof buf, "pixel (%zu,%zu) sample %zu: %s differs%s", p % size_t(r.width),
                  p / size_t(r.width), i % size_t(r.spp), names[int(cat)],
                  fail        ? " (unexplained)"
                  : tolerated ? " (within tolerance)"
                              : " (explained)");
    s.examples.push_back(buf);
  }
}

namespace {

// Sample by sample: coverage, winner, depth (ULPs) and colour (tolerance), each difference
// explained or not by what happened to the winners' grids and leaves.
void diff_samples(const StageData& a, const StageData& b, const DumpDiffOptions& opt,
                  const GridMatch& m, const std::vector<int>& region_a,
                  const std::vector<int>& region_b, DumpDiffResult& r) {
  const GridStageDiff& g = r.grids;
  const std::vector<char>& grid_differs_a = m.differs_a;
  const std::vector<char>& grid_differs_b = m.differs_b;
  SampleStageDiff& s = r.samples;
  if (start_sample_stage(a, b, opt, r)) {
    // Is a difference at a sample explained by what happened to the winners' grids?
    auto grid_state_a = [&](uint32_t gi) -> int {
      if (gi >= a.grids.size()) return 2;
      const int reg = region_a[a.grids[gi].leaf_index];
      if (reg >= 0) return r.leaves.regions[size_t(reg)].explained ? 1 : 2;
      return grid_differs_a[gi];
    };
    auto grid_state_b = [&](uint32_t gi) -> int {
      if (gi >= b.grids.size()) return 2;
      const int reg = region_b[b.grids[gi].leaf_index];
      if (reg >= 0) return r.leaves.regions[size_t(reg)].explained ? 1 : 2;
      return grid_differs_b[gi];
    };
    for (size_t i = 0; i < a.samples.size(); ++i) {
      const SampleDumpRecord &x = a.samples[i], &y = b.samples[i];
      const bool hx = x.key != kEmptyKey, hy = y.key != kEmptyKey;
      SampleDiffCategory cat = SampleDiffCategory::kEqual;
      bool fail = false;
      bool beyond_limit = false;  // depth past max_depth_ulps or colour past the tolerance
      if (!hx && !hy) continue;
      // Explanation: the winners' grids differ within tolerance or their leaves diverged
      // explainably. 0: grids identical (so the difference is unexplained).
      int state = 0;
      if (hx) state = std::max(state, grid_state_a(x.grid));
      if (hy) state = std::max(state, grid_state_b(y.grid));
      const bool explained_by_geometry = state == 1;
      if (hx != hy) {
        cat = SampleDiffCategory::kCoverage;
        (hx ? s.coverage_a_only : s.coverage_b_only)++;
        fail = !explained_by_geometry;
      } else {
        const bool same_winner = x.grid < a.grids.size() && y.grid < b.grids.size() &&
                                 key_of(a.leaves[a.grids[x.grid].leaf_index]) ==
                                     key_of(b.leaves[b.grids[y.grid].leaf_index]) &&
                                 x.mp == y.mp;
        if (!same_winner) {
          cat = SampleDiffCategory::kWinner;
          ++s.winner_differ;
          fail = !explained_by_geometry;
        } else if (uint32_t(x.key) != uint32_t(y.key)) {
          // The same micropolygon under another id: depth ties would break differently.
          cat = SampleDiffCategory::kWinner;
          ++s.id_differ;
          fail = true;
        } else {
          const float da = key_depth(x.key), db = key_depth(y.key);
          if (float_bits(da) != float_bits(db)) {
            const int64_t u = ulp_distance(da, db, true);
            s.max_depth_ulps = std::max(s.max_depth_ulps, u);
            ++s.depth_differ;
            cat = SampleDiffCategory::kDepth;
            if (u > opt.max_depth_ulps) {
              beyond_limit = true;
              ++s.depth_over;
              fail = !explained_by_geometry && !g.mixed_precision;
            }
          }
          double ce = 0;
          for (int c = 0; c < 3; ++c) {
            const double e = std::fabs(double(x.color[c]) - double(y.color[c]));
            ce = std::isnan(e) ? INFINITY : std::max(ce, e);
          }
          if (ce > 0) {
            ++s.color_differ;
            s.max_color_abs = std::max(s.max_color_abs, ce);
            if (cat == SampleDiffCategory::kEqual) cat = SampleDiffCategory::kColor;
            if (!(ce <= opt.color_tolerance)) {
              beyond_limit = true;
              ++s.color_over;
              fail = fail || !(g.mixed_precision && state == 1);
            }
          }
        }
      }
      if (cat == SampleDiffCategory::kEqual) continue;
      // Same winner and depth, colour within tolerance: equal by the pass rule.
      const bool tolerated =
          !fail && cat == SampleDiffCategory::kColor && !g.mixed_precision && !beyond_limit;
      record_sample(r, opt, i, cat, fail, tolerated);
    }
    if (s.failed)
      s.status = DumpDiffStatus::kFail;
    else if (s.explained)
      s.status = DumpDiffStatus::kExplained;
  }
}

}  // namespace

DiffModel resolve_diff_model(const DumpDiffOptions& opt, const FrameInfo& a, const FrameInfo& b) {
  if (opt.model != DiffModel::kAuto) return opt.model;
  // Dumps that predate the field ("unknown") were compared in ULPs; they still are.
  const bool contracted = a.arithmetic == "contracted" || b.arithmetic == "contracted";
  return contracted || a.precision != b.precision ? DiffModel::kBound : DiffModel::kUlps;
}

DumpDiffResult diff_dumps(const StageData& a, const StageData& b, const DumpDiffOptions& opt) {
  DumpDiffResult r;
  diff_info(a.info, b.info, r);
  r.width = a.info.width;
  r.height = a.info.height;
  r.spp = a.info.sampler.spp();
  std::map<LeafKey, size_t> ka, kb;
  std::vector<int> region_a, region_b;
  diff_leaves(a, b, opt, r, ka, kb, region_a, region_b);
  if (resolve_diff_model(opt, a.info, b.info) == DiffModel::kBound) {
    if (!opt.scene)
      throw std::invalid_argument(
          "comparing " + a.info.arithmetic + " " + a.info.precision + " with " + b.info.arithmetic +
          " " + b.info.precision +
          " arithmetic needs the error model, and the model needs the scene both were rendered "
          "from (dump-diff --scene FILE.rib)");
    const DumpBounds ba = compute_bounds(a, *opt.scene, opt.normal_threshold);
    const DumpBounds bb = compute_bounds(b, *opt.scene, opt.normal_threshold);
    diff_grids_model(a, b, opt, kb, ba, bb, r);
    diff_samples_model(a, b, opt, region_a, region_b, ba, bb, r);
    if (opt.image_a && opt.image_b)
      diff_pixels_model(a, b, *opt.image_a, *opt.image_b, *opt.scene, r);
  } else {
    const GridMatch m = diff_grids(a, b, opt, kb, r);
    diff_samples(a, b, opt, m, region_a, region_b, r);
  }
  r.status = worst(r.status, worst(worst(r.leaves.status, r.grids.status), r.samples.status));
  if (r.status == DumpDiffStatus::kEqual && !r.info_differences.empty()) {
    // Same records from different backends/precisions are still "equal".
    bool only_labels = true;
    for (const std::string& d : r.info_differences)
      only_labels = only_labels && (d.rfind("backend", 0) == 0 || d.rfind("precision", 0) == 0 ||
                                    d.rfind("arithmetic", 0) == 0);
    if (!only_labels) r.status = DumpDiffStatus::kExplained;
  }
  return r;
}

}  // namespace reyes
