#pragma once
// App glue of the render block (issue 7): `run --video`, `render DIR`, scenario.yaml.
#include "imacatch/experiment/scenario.hpp"
#include "imacatch/metrics/trial_log.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

namespace imacatch::app {

struct VideoRequest {
  double fps = 50.0;
  double slowmo = 1.0;       // K > 1: the 50 ms around the first contact at K x more frames
  std::string camera = "catch";
  bool expensive = false;    // shadows, reflections, skybox, multisampling (~5x slower)
  bool overlays = true;
};

// --fps, --slowmo, --camera, --hq, --no-overlays.
void add_video_options(CLI::App& sub, VideoRequest& req);

// Writes dir/snapshots.png and then dir/trial.mp4 (the replay of log on the testbed the
// scenario describes). Returns "" on success, else what failed (no OpenGL context, no ffmpeg,
// encoder error); whatever could be written is written. Prints a one-line summary to stderr.
std::string write_trial_video(const metrics::TrialLog& log, const experiment::Scenario& scenario,
                              const std::filesystem::path& dir, const VideoRequest& req);

// dir/scenario.yaml: the scenario file with every --set / --method / --seed override applied
// (dotted keys, YAML values, as load_scenario applies them), so `render DIR` can rebuild the
// same testbed. Returns "" or the reason it was not written.
std::string write_resolved_scenario(const std::string& scenario_file, const experiment::Overrides& overrides,
                                    const std::filesystem::path& dir);

}  // namespace imacatch::app
