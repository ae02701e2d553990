// `reyes verify` over a list of scenes: each scene's report in its own folder of the report
// directory, and an index (index.json, index.html) of their verdicts, assembled from the
// reports that are there, so it works the same after a local run and after a Slurm job array.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace reyes {

// The folder of each scene inside the report directory: its file stem, made unique by a
// numeric suffix when two scenes share a stem ("teapot", "teapot-2").
std::vector<std::string> verify_scene_folders(const std::vector<std::string>& scenes);

// DIR/scenes.json: the scenes and their folders, for the job that assembles the index.
void write_verify_scene_list(const std::string& dir, const std::vector<std::string>& scenes);
std::vector<std::string> read_verify_scene_list(const std::string& dir);

// Reads DIR/<folder>/report.json of every scene (a scene without one is "missing", which
// counts as fail) and writes DIR/index.json and DIR/index.html. Returns index.json's content;
// its "exit_status" is the worst verdict (0 pass, 1 warn, 2 fail).
nlohmann::json assemble_verify_index(const std::string& dir, const std::string& command);

}  // namespace reyes
