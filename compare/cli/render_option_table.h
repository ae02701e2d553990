// The render options as one table: each row is the only definition of one option (its flag,
// field, help, which backends read it, whether it changes the image, how it appears in a
// reference tag and in an image's metadata). The command line, the backend refusals, the
// EXR header's settings line, the stats and bench JSON, the sweep's plan and cache key, the
// reproduce and Slurm job commands and the reference-image tag are all made from it, so a new
// option is one row in render_option_table.cpp (see the comment there).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "render_cli.h"

namespace reyes {

// What an option is for; the commands add the groups they take.
enum class OptionRole {
  kSceneOverride,  // overrides a scene's own value (Format, PixelSamples, ...)
  kRenderSetting,  // a RenderSettings field both backends read
  kLimit,          // a resource limit: refuses a frame, never changes it
  kConsole,        // what is printed (--quiet) or refused (--strict); never reaches a render
  kBackend,        // --backend
  kGpuSwitch,      // RenderSettings::gpu: the GPU's switches
};

// Which backends read an option. An option given on the command line to a command whose
// only backend does not read it is refused (exit 64); with --backend both the backend that
// does not read it renders without it.
enum class OptionReach {
  kAll,
  kCpu,               // a CPU switch (--threads)
  kGpu,               // a GPU switch (--gpu-*)
  kCpuBeyondDefault,  // the GPU renders only the default value (--precision float)
};

using OptionField = std::variant<std::string RenderCliOptions::*, int RenderCliOptions::*,
                                 float RenderCliOptions::*, uint32_t RenderCliOptions::*,
                                 uint64_t RenderCliOptions::*, bool RenderCliOptions::*>;

struct RenderOptionRow {
  const char* flag;  // the CLI11 names, e.g. "--quiet,-q"; the first is the printed one
  const char* key;   // the field's name: the JSON key and the metadata key
  OptionRole role;
  OptionReach reach;
  bool changes_image;  // in the reference tag, the EXR settings line and the regenerate line
  OptionField field;
  std::string help;
  void (*check)(CLI::Option*);  // CLI11 validators and default display; nullptr: none
  // The reference tag's part for a value other than the default ("" for none); set exactly
  // for the rows that change the image.
  std::string (*tag)(const std::string& value);
  // The value a frame was rendered with (after the scene's own values), for the image's
  // metadata; set exactly for the rows that change the image.
  std::string (*effective)(const Scene& scene, const RenderSettings& settings);
  bool hidden = false;  // a test hook: parsed, not listed by --help
};

const std::vector<RenderOptionRow>& render_option_rows();
// nullptr when no row has that key.
const RenderOptionRow* find_render_option(const std::string& key);

// The row's value in `o` as it is typed on the command line ("0.25", "on", "true").
std::string option_text(const RenderOptionRow& row, const RenderCliOptions& o);
bool option_is_default(const RenderOptionRow& row, const RenderCliOptions& o);
// Adds the row's option to `app`, bound to its field in `o`; records in o.given when given.
CLI::Option* add_option_row(CLI::App* app, const RenderOptionRow& row, RenderCliOptions& o);

// Which rows a printer takes.
enum class OptionSet {
  kChangesImage,     // what a reference image depends on
  kReachesRenderer,  // every row but kConsole: what a job must repeat to render the same
  kAll,
};
bool in_option_set(const RenderOptionRow& row, OptionSet set);

// The options of `o` that differ from their default, as command-line words in table order
// ("--spp" "4" "--quiet"), values shell-quoted.
std::string option_command_text(const RenderCliOptions& o, OptionSet set);
// Every row of `set` with its value (defaults included), as text: the sweep plan's record of
// the options and its cache key.
nlohmann::json options_to_json(const RenderCliOptions& o, OptionSet set);
// The inverse of options_to_json: the values go through the command-line parser, so they
// are checked as typed options are. Throws std::invalid_argument for an unknown key or a
// value the option refuses.
RenderCliOptions options_from_json(const nlohmann::json& j);

// The name a reference made at these options carries: "" at the defaults, else e.g.
// "256x256_spp4", the tag parts of the image-changing rows in table order.
std::string reference_tag(const RenderCliOptions& o);
// The settings a frame was rendered with, for the EXR header: "resolution=640x480 spp=16
// shading_rate=1 ...", every image-changing row.
std::string settings_summary(const Scene& scene, const RenderSettings& settings);
// Throws SettingRefused when an option given to `o` (o.given) is not read by `backend` and
// the command renders on that backend only (or, kCpuBeyondDefault, renders on it at all).
void refuse_unread_options(const RenderCliOptions& o, Backend backend);

}  // namespace reyes
