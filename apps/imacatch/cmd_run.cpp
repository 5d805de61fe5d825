// imacatch run SCENARIO.yaml [--method M] [--out DIR] [--seed N] [--set key=value]...
//                            [--video [--fps N] [--slowmo K] [--camera NAME] [--hq] [--no-overlays]]
#include "command_registry.hpp"
#include "support_flags.hpp"
#include "support_outputs.hpp"
#include "support_render.hpp"

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/trial.hpp"

#include <iostream>

namespace {

struct RunOptions {
  std::string scenario;
  std::string method;
  std::string out;
  std::int64_t seed = -1;
  std::vector<std::string> set;
  bool video = false;
  imacatch::app::VideoRequest video_req;
};

void setup_run(CLI::App& sub) {
  auto opts = std::make_shared<RunOptions>();
  sub.add_option("scenario", opts->scenario, "scenario file (configs/*.yaml)")->required();
  sub.add_option("--method", opts->method, "method: HOLD, FP-KL, FP-KH, VM-KL, VM-KH, VM-SIC, VM-VIC, each optionally -DIM or -RMM");
  sub.add_option("--out", opts->out, "output folder (default out/<scenario>)");
  sub.add_option("--seed", opts->seed, "random seed (overrides the scenario's)")->check(imacatch::app::seed_value());
  sub.add_option("--set", opts->set, "override a scenario field, e.g. --set ball.restitution=0.5")->take_all();
  sub.add_flag("--video", opts->video, "also write trial.mp4 (replay through ffmpeg) and snapshots.png");
  imacatch::app::add_video_options(sub, opts->video_req);
  sub.callback([opts] {
    using namespace imacatch;
    experiment::Overrides ov;
    try {
      ov = experiment::parse_overrides(opts->set);
    } catch (const ConfigError& e) {  // a malformed --set is a command-line error
      throw app::CommandError(e.what(), app::kExitUsage);
    }
    if (!opts->method.empty()) ov.emplace_back("method", opts->method);
    if (opts->seed >= 0) ov.emplace_back("seed", std::to_string(opts->seed));
    const experiment::Scenario sc = experiment::load_scenario(opts->scenario, ov);
    const std::filesystem::path dir =
        opts->out.empty() ? std::filesystem::path("out") / app::output_name(sc.name) : std::filesystem::path(opts->out);
    std::cerr << "run: " << sc.name << " / " << sc.method << ": simulating " << sc.duration_s << " s ...\n";
    const experiment::TrialResult result = experiment::run_trial(sc);
    std::cerr << "run: simulated in " << result.wall_s << " s; writing " << dir.string() << "\n";
    const nlohmann::json metrics = app::write_trial_outputs(result, sc, dir);
    if (const std::string e = app::write_resolved_scenario(opts->scenario, ov, dir); !e.empty())
      throw app::CommandError("scenario.yaml not written: " + e + " (metrics.json and log.csv are written)",
                              app::kExitOutputError);
    const std::string title = sc.name + " / " + sc.method + (metrics["success"].get<bool>() ? " - caught" : " - not caught") +
                              (sc.safety_enabled && metrics["safety_lock"].get<bool>() ? " (safety lock)" : "");
    const std::string plot_error = app::write_report_png(dir, metrics, title);
    std::cout << metrics.dump(2) << "\n";
    if (opts->video) {
      if (const std::string e = app::write_trial_video(result.log, sc, dir, opts->video_req); !e.empty())
        throw app::CommandError("trial.mp4 not written: " + e + " (metrics.json and log.csv are written" +
                                    (plot_error.empty() ? ", and report.png)" : "; report.png not written: " + plot_error + ")"),
                                4);
    }
    if (!plot_error.empty())
      throw app::CommandError("report.png not written: " + plot_error + " (metrics.json and log.csv are written)",
                              app::kExitOutputError);
    if (!result.sim_error.empty()) throw app::CommandError("trial failed in the physics: " + result.sim_error, 3);
    // A trial that ran but did not catch is not a success: exit 3 (every output is written).
    // HOLD (the robot holds its pose, no catch attempted) is judged by the physics alone.
    if (sc.method != "HOLD" && !metrics["success"].get<bool>()) {
      const std::string why = metrics["safety_lock"].get<bool>()
                                  ? "safety lock: " + metrics["lock_reason"].get<std::string>()
                                  : std::string("the ball is not at rest in the basket at the end");
      throw app::CommandError("trial not caught (" + why + "); outputs written to " + dir.string(), app::kExitNotSuccess);
    }
  });
}

const imacatch::app::CommandRegistrar reg{"run", "run one trial of a scenario; writes metrics.json, log.csv, report.png", &setup_run};

}  // namespace
