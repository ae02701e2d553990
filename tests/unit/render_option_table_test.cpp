// The render option table (compare/cli/render_option_table.h) walked row by row: every
// option set to a value other than its default is printed every way the tool prints it,
// parsed back, and followed to the renderer, the sweep's cache key, the reference tag, the
// EXR settings line and the backend refusals.
#include "render_option_table.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "render_cli.h"
#include "reyes/backend/render.h"
#include "reyes/compare/sweep_axes.h"

namespace reyes {
namespace {

// A value other than the default for every row; a row without one fails AllRowsHaveAValue,
// so a new option cannot skip this test.
const std::map<std::string, std::string> kSampleValues = {
    {"resolution", "64x48"},
    {"spp", "9"},
    {"shading_rate", "0.25"},
    {"precision", "double"},
    {"raster", "nearest"},
    {"sampler", "coherent"},
    {"repeat_tile", "8"},
    {"seed", "7"},
    {"dicing", "per-leaf"},
    {"displacement", "off"},
    {"threads", "3"},
    {"max_memory", "8G"},
    {"max_work_items", "1000"},
    {"quiet", "true"},
    {"strict", "true"},
    {"backend", "both"},
    {"gpu_schedule", "multipass"},
    {"gpu_device", "1"},
    {"gpu_min_blocks", "2"},
    {"gpu_sample_table", "off"},
    {"gpu_resolve", "raster"},
    {"gpu_filter", "direct"},
    {"gpu_max_memory", "4G"},
    {"gpu_band_rows", "16"},
    {"gpu_inject_fault", "trap"},
};

bool is_flag(const RenderOptionRow& row) {
  return std::holds_alternative<bool RenderCliOptions::*>(row.field);
}

// Parses command-line words with every option of the table, as `reyes verify` adds them.
RenderCliOptions parse_words(std::vector<std::string> words) {
  RenderCliOptions o;
  CLI::App app;
  add_render_cli_options(&app, o);
  add_backend_option(&app, o, true);
  add_gpu_cli_options(&app, o, true);
  std::reverse(words.begin(), words.end());
  app.parse(words);
  return o;
}

std::vector<std::string> words_of(const RenderOptionRow& row, const std::string& value) {
  const std::string flag = std::string(row.flag).substr(0, std::string(row.flag).find(','));
  if (is_flag(row)) return {flag};
  return {flag, value};
}

// Everything of a scene and its settings an option can reach, as text (written here, apart
// from the table, so a row that never reaches the renderer shows as no change).
std::string renderer_state(const Scene& scene, const RenderSettings& s) {
  const RenderOptions& r = scene.options;
  const GpuSettings& g = s.gpu;
  return std::to_string(r.xres) + " " + std::to_string(r.yres) + " " +
         std::to_string(r.pixel_samples_x) + " " + std::to_string(r.pixel_samples_y) + " " +
         std::to_string(r.shading_rate) + " " + std::to_string(r.crack_free_dicing) + " " +
         std::to_string(r.displacement) + " | " + std::to_string(int(s.precision)) + " " +
         std::to_string(int(s.rasterizer)) + " " + std::to_string(int(s.time_lens)) + " " +
         std::to_string(s.repeat_tile) + " " + std::to_string(s.seed) + " " +
         std::to_string(s.threads) + " " + std::to_string(s.max_memory_bytes) + " " +
         std::to_string(s.max_work_items) + " | " + std::to_string(int(g.schedule)) + " " +
         std::to_string(g.device) + " " + std::to_string(g.megakernel_min_blocks) + " " +
         std::to_string(g.sample_table) + " " + std::to_string(int(g.resolve)) + " " +
         std::to_string(int(g.filter)) + " " + std::to_string(g.max_device_memory) + " " +
         std::to_string(g.band_rows) + " " + std::to_string(g.inject_trap);
}

std::string renderer_state(const RenderCliOptions& o, Backend backend) {
  Scene scene;
  apply_overrides(scene, o);
  return renderer_state(scene, render_settings_for(o, backend));
}

// The backend a row's value is rendered on (the GPU reads the GPU switches).
Backend reader_of(const RenderOptionRow& row) {
  return row.reach == OptionReach::kGpu ? Backend::kGpu : Backend::kCpu;
}

// One option set on top of the defaults, with --backend naming the backend that reads it.
RenderCliOptions with_value(const RenderOptionRow& row) {
  std::vector<std::string> words = words_of(row, kSampleValues.at(row.key));
  if (row.role != OptionRole::kBackend) {
    words.push_back("--backend");
    words.push_back(backend_name(reader_of(row)));
  }
  return parse_words(words);
}

TEST(RenderOptionTable, AllRowsHaveAValueAndUniqueNames) {
  std::set<std::string> keys, flags;
  for (const RenderOptionRow& row : render_option_rows()) {
    EXPECT_TRUE(kSampleValues.count(row.key)) << row.key << " has no sample value here";
    EXPECT_TRUE(keys.insert(row.key).second) << row.key;
    EXPECT_TRUE(flags.insert(row.flag).second) << row.flag;
    EXPECT_FALSE(row.help.empty()) << row.key;
    // The image-changing rows, and only they, are in the reference tag and the EXR line.
    EXPECT_EQ(row.changes_image, row.tag != nullptr) << row.key;
    EXPECT_EQ(row.changes_image, row.effective != nullptr) << row.key;
    EXPECT_EQ(find_render_option(row.key), &row);
  }
  EXPECT_EQ(keys.size(), kSampleValues.size());
}

TEST(RenderOptionTable, EveryValueParsesAndPrintsBack) {
  for (const RenderOptionRow& row : render_option_rows()) {
    SCOPED_TRACE(row.key);
    const std::string value = kSampleValues.at(row.key);
    const RenderCliOptions o = parse_words(words_of(row, value));
    EXPECT_EQ(option_text(row, o), value);
    EXPECT_FALSE(option_is_default(row, o));
    if (!is_flag(row)) {
      EXPECT_TRUE(o.given.count(row.key));
    }
    // Every other row keeps its default.
    for (const RenderOptionRow& other : render_option_rows())
      if (&other != &row) {
        EXPECT_TRUE(option_is_default(other, o)) << other.key;
      }

    // As the reproduce and job commands print it, typed again.
    const std::string text = option_command_text(o, OptionSet::kAll);
    EXPECT_NE(text.find(std::string(words_of(row, value)[0])), std::string::npos) << text;
    std::vector<std::string> words;
    for (size_t at = 0, next; at < text.size(); at = next + 1) {
      next = std::min(text.find(' ', at), text.size());
      std::string w = text.substr(at, next - at);
      if (w.size() >= 2 && w.front() == '\'') w = w.substr(1, w.size() - 2);
      words.push_back(w);
    }
    EXPECT_EQ(option_text(row, parse_words(words)), value) << text;

    // As the sweep plan records it (defaults included), read back by a Slurm job.
    const RenderCliOptions back = options_from_json(options_to_json(o, OptionSet::kAll));
    for (const RenderOptionRow& r : render_option_rows())
      EXPECT_EQ(option_text(r, back), option_text(r, o)) << r.key;
  }
}

TEST(RenderOptionTable, EverySettingReachesTheRendererAndTheCacheKey) {
  const RenderCliOptions defaults;
  for (const RenderOptionRow& row : render_option_rows()) {
    if (row.role == OptionRole::kBackend) continue;
    SCOPED_TRACE(row.key);
    const RenderCliOptions o = with_value(row);
    const Backend b = reader_of(row);
    if (row.role == OptionRole::kConsole) {  // printing and refusing only
      EXPECT_EQ(renderer_state(o, b), renderer_state(defaults, b));
      continue;
    }
    EXPECT_NE(renderer_state(o, b), renderer_state(defaults, b));
    // The sweep's points are cached under this JSON: a changed option is a new key.
    EXPECT_NE(options_to_json(o, OptionSet::kReachesRenderer).dump(),
              options_to_json(defaults, OptionSet::kReachesRenderer).dump());
  }
  // What never reaches a render stays out of the key.
  RenderCliOptions quiet;
  quiet.quiet = quiet.strict = true;
  EXPECT_EQ(options_to_json(quiet, OptionSet::kReachesRenderer),
            options_to_json(defaults, OptionSet::kReachesRenderer));
}

TEST(RenderOptionTable, ImageChangingRowsTagTheReferenceAndTheImageHeader) {
  const RenderCliOptions defaults;
  Scene default_scene;
  apply_overrides(default_scene, defaults);
  const std::string default_line =
      settings_summary(default_scene, render_settings_for(defaults, Backend::kCpu));
  EXPECT_EQ(reference_tag(defaults), "");
  std::set<std::string> tags;
  for (const RenderOptionRow& row : render_option_rows()) {
    SCOPED_TRACE(row.key);
    const RenderCliOptions o = with_value(row);
    if (!row.changes_image) {
      EXPECT_EQ(reference_tag(o), "");
      EXPECT_EQ(option_command_text(o, OptionSet::kChangesImage), "");
      continue;
    }
    EXPECT_TRUE(tags.insert(reference_tag(o)).second) << reference_tag(o);
    EXPECT_NE(reference_tag(o), "");
    EXPECT_NE(option_command_text(o, OptionSet::kChangesImage), "");
    Scene scene;
    apply_overrides(scene, o);
    const std::string line = settings_summary(scene, render_settings_for(o, Backend::kCpu));
    EXPECT_NE(line, default_line);
    EXPECT_NE(line.find(std::string(row.key) + "=" + kSampleValues.at(row.key)), std::string::npos)
        << line;
  }
}

TEST(RenderOptionTable, SweepAxesOfTheSameNameSetWhatTheOptionSets) {
  // The sweep's axes (compare/src/sweep_axes.cpp) are a table of their own; where an axis and
  // an option share a name, the axis must set exactly what the option sets.
  const RenderCliOptions defaults;
  int shared = 0;
  for (const SweepAxis& axis : sweep_axes()) {
    const RenderOptionRow* row = find_render_option(axis.name);
    if (!row) continue;  // a scene value without an option (shutter, grid_size, filter)
    SCOPED_TRACE(axis.name);
    ++shared;
    Scene scene;
    apply_overrides(scene, defaults);
    RenderSettings settings = render_settings_for(defaults, Backend::kCpu);
    axis.apply(axis.canonical(kSampleValues.at(row->key)), scene, settings);
    EXPECT_EQ(renderer_state(scene, settings), renderer_state(with_value(*row), Backend::kCpu));
  }
  EXPECT_EQ(shared, 8);
}

TEST(RenderOptionTable, ReferenceTagsKeepTheirNames) {
  // The committed references are named by these tags (fixtures/*@TAG.exr).
  EXPECT_EQ(reference_tag(parse_words({"--resolution", "256x256", "--spp", "4"})), "256x256_spp4");
  EXPECT_EQ(reference_tag(parse_words({"--shading-rate", "0.5", "--sampler", "repetitive",
                                       "--repeat-tile", "8", "--dicing", "per-leaf"})),
            "sr0.5_repetitive_tile8_perleaf");
}

TEST(RenderOptionTable, OptionsABackendDoesNotReadAreRefused) {
  for (const RenderOptionRow& row : render_option_rows()) {
    if (row.reach == OptionReach::kAll) continue;
    SCOPED_TRACE(row.key);
    const Backend other = reader_of(row) == Backend::kGpu ? Backend::kCpu : Backend::kGpu;
    std::vector<std::string> words = words_of(row, kSampleValues.at(row.key));
    words.push_back("--backend");
    words.push_back(backend_name(other));
    const RenderCliOptions alone = parse_words(words);
    try {
      render_settings_for(alone, other);
      ADD_FAILURE() << "not refused";
    } catch (const SettingRefused& e) {
      EXPECT_NE(std::string(e.what()).find(words[0]), std::string::npos) << e.what();
    }
    // With both backends, the one that does not read a switch renders without it; a value the
    // GPU cannot render is refused there still.
    words.back() = "both";
    const RenderCliOptions both = parse_words(words);
    if (row.reach == OptionReach::kCpuBeyondDefault)
      EXPECT_THROW(render_settings_for(both, other), SettingRefused);
    else
      EXPECT_NO_THROW(render_settings_for(both, other));
  }
}

TEST(RenderOptionTable, PlansReadBackOldNumbersAndRefuseBadValues) {
  // A plan written when the values were JSON numbers.
  const nlohmann::json old = {
      {"spp", 4}, {"shading_rate", 0.5}, {"seed", 3}, {"sampler", "random"}};
  const RenderCliOptions o = options_from_json(old);
  EXPECT_EQ(o.spp, 4);
  EXPECT_EQ(o.shading_rate, 0.5f);
  EXPECT_EQ(o.seed, 3u);
  EXPECT_THROW(options_from_json({{"no_such_option", "1"}}), std::invalid_argument);
  EXPECT_THROW(options_from_json({{"spp", "2000"}}), std::invalid_argument);
  EXPECT_THROW(options_from_json({{"raster", "fancy"}}), std::invalid_argument);
}

}  // namespace
}  // namespace reyes
