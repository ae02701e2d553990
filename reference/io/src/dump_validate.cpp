#include "dump_validate.h"

#include "reyes/core/records.h"
#include "reyes/io/dump.h"

namespace reyes::dump_detail {

namespace {

std::string where(const std::string& dir, const char* file, const std::string& what) {
  return dir + "/" + file + ": " + what;
}

void validate_leaves(const StageData& d, const std::string& dir) {
  for (size_t i = 1; i < d.leaves.size(); ++i)
    if (!leaf_less(d.leaves[i - 1], d.leaves[i]))
      throw DumpError(where(dir, "leaves.rdump",
                            "leaf " + std::to_string(i) +
                                " is out of canonical order (or repeats " + "leaf " +
                                std::to_string(i - 1) + ")"));
}

void validate_grids(const StageData& d, const std::string& dir) {
  size_t next_leaf = 0;  // grids come in leaf order, one per diced leaf
  for (size_t g = 0; g < d.grids.size(); ++g) {
    const GridHeader& h = d.grids[g];
    const std::string name = "grid " + std::to_string(g);
    if (h.leaf_index >= d.leaves.size())
      throw DumpError(where(dir, "grids.rdump", name + " names a leaf that does not exist"));
    for (; next_leaf < h.leaf_index; ++next_leaf)
      if (d.leaves[next_leaf].outcome == uint8_t(LeafOutcome::kDiced))
        throw DumpError(
            where(dir, "grids.rdump", "diced leaf " + std::to_string(next_leaf) + " has no grid"));
    if (h.leaf_index < next_leaf)
      throw DumpError(where(dir, "grids.rdump", name + " is out of leaf order"));
    const LeafRecord& leaf = d.leaves[h.leaf_index];
    if (leaf.outcome != uint8_t(LeafOutcome::kDiced))
      throw DumpError(where(dir, "grids.rdump", name + " belongs to a leaf that was not diced"));
    if (h.prim_id != leaf.prim_id || h.nu != leaf.nu || h.nv != leaf.nv || h.nu == 0 || h.nv == 0)
      throw DumpError(
          where(dir, "grids.rdump", name + " disagrees with its leaf about prim id or dice rate"));
    next_leaf = h.leaf_index + 1;
  }
  for (; next_leaf < d.leaves.size(); ++next_leaf)
    if (d.leaves[next_leaf].outcome == uint8_t(LeafOutcome::kDiced))
      throw DumpError(
          where(dir, "grids.rdump", "diced leaf " + std::to_string(next_leaf) + " has no grid"));
}

void validate_samples(const StageData& d, const std::string& dir) {
  for (size_t i = 0; i < d.samples.size(); ++i) {
    const SampleDumpRecord& s = d.samples[i];
    const bool covered = s.key != kEmptyKey;
    bool ok;
    if (!covered)
      ok = s.grid == ~0u && s.mp == ~0u;
    else
      ok = s.grid < d.grids.size() &&
           s.mp < uint32_t(d.grids[s.grid].nu) * uint32_t(d.grids[s.grid].nv);
    if (!ok)
      throw DumpError(where(dir, "samples.rdump",
                            "sample " + std::to_string(i) +
                                (covered ? " is covered by a micropolygon the dump does not have"
                                         : " is empty but names a winner")));
  }
}

}  // namespace

void validate_records(const StageData& d, const std::string& dir) {
  validate_leaves(d, dir);
  validate_grids(d, dir);
  validate_samples(d, dir);
}

}  // namespace reyes::dump_detail
