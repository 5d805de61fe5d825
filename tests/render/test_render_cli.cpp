// `imacatch run --video`, `imacatch render` and a missing encoder, end to end. The MP4s are probed
// with ffprobe (part of ffmpeg, installed by scripts/setup.sh). Skips only when the machine
// has no OSMesa OpenGL context (the CLI says "no renderer"). `track --video` runs on the
// perception tests' simulated throw (tests/perception/sim_scenarios.hpp), 400 ms, as EVT 2.0.
#include "imacatch/metrics/trial_log.hpp"
#include "imacatch/perception/event_reader.hpp"
#include "imacatch/perception/event_writer.hpp"
#include "imacatch/render/replay.hpp"
#include "sim_scenarios.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;
namespace ip = imacatch::perception;

namespace {

struct CliResult {
  int code;
  std::string out;
};

CliResult sh(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

CliResult cli(const std::string& args, const std::string& env = "") {
  return sh(env + (env.empty() ? "" : " ") + IMACATCH_CLI + std::string(" ") + args);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("imacatch_test_render_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string drop() { return (imacatch::test::config_dir() / "drop-1d.yaml").string(); }

#define SKIP_WITHOUT_RENDERER(r)                                                                         \
  if ((r).out.find("no renderer") != std::string::npos && (r).out.find("OSMesa") != std::string::npos) \
  GTEST_SKIP() << "no OSMesa OpenGL context on this machine, video not tested: " << (r).out

// ffprobe's key=value lines.
std::map<std::string, std::string> probe(const fs::path& mp4) {
  const CliResult r = sh("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                         "stream=nb_read_frames,width,height,r_frame_rate -show_entries format=duration "
                         "-of default=noprint_wrappers=1 '" + mp4.string() + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  std::map<std::string, std::string> kv;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  return kv;
}

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::array<unsigned char, 24> h{};
  in.read(reinterpret_cast<char*>(h.data()), h.size());
  EXPECT_TRUE(in.good()) << p;
  EXPECT_EQ(h[1], 'P');
  auto be = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  return {be(16), be(20)};
}

imacatch::metrics::TrialLog read_log(const fs::path& dir) { return imacatch::metrics::read_csv(dir / "log.csv"); }

}  // namespace

TEST(RenderCli, RunVideoWritesAnMp4WithTheRequestedFramesAndTheSnapshotStrip) {
  const fs::path d = fresh_dir("run");
  const CliResult r = cli("run " + drop() + " --set method=HOLD --set duration_s=0.5 --video --out " + d.string());
  SKIP_WITHOUT_RENDERER(r);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(d / "trial.mp4")) << r.out;
  EXPECT_TRUE(fs::exists(d / "metrics.json"));
  EXPECT_TRUE(fs::exists(d / "scenario.yaml"));
  auto kv = probe(d / "trial.mp4");
  EXPECT_EQ(kv["nb_read_frames"], "25") << "0.5 s at 50 fps";
  EXPECT_EQ(kv["r_frame_rate"], "50/1");
  EXPECT_NEAR(std::stod(kv["duration"]), 0.5, 1e-6);
  EXPECT_EQ(kv["width"], "640");  // models/panda_basket.xml offwidth x offheight
  EXPECT_EQ(kv["height"], "480");
  // Snapshots: one 320 x 240 tile (half size) per moment (release, [detection], mid pre-catch,
  // contact, end of post-catch).
  const auto moments = imacatch::render::snapshot_moments(read_log(d));
  EXPECT_GE(moments.size(), 4u);
  const auto [w, h] = png_size(d / "snapshots.png");
  EXPECT_EQ(w, 320 * static_cast<int>(moments.size()));
  EXPECT_EQ(h, 240);
}

TEST(RenderCli, SlowMotionAddsFramesAroundTheContactAndRenderReplaysARun) {
  const fs::path d = fresh_dir("slowmo");
  CliResult r = cli("run " + drop() + " --set method=HOLD --set duration_s=0.5 --video --slowmo 10 --out " + d.string());
  SKIP_WITHOUT_RENDERER(r);
  ASSERT_EQ(r.code, 0) << r.out;
  const imacatch::metrics::TrialLog log = read_log(d);
  imacatch::render::VideoOptions opt;
  opt.slowmo = 10;
  const std::size_t expected = imacatch::render::frame_times(log, opt).size();
  // 0.5 s at 50 fps = 25 frames, of which the (grid-aligned) 60 ms around the contact at 0.286 s
  // become 30: 25 - 3 + 30 = 52.
  EXPECT_EQ(expected, 52u);
  auto kv = probe(d / "trial.mp4");
  EXPECT_EQ(kv["nb_read_frames"], std::to_string(expected));
  EXPECT_NEAR(std::stod(kv["duration"]), static_cast<double>(expected) / 50.0, 1e-6);

  // render DIR at another rate, from log.csv and scenario.yaml.
  fs::remove(d / "trial.mp4");
  fs::remove(d / "snapshots.png");
  r = cli("render " + d.string() + " --fps 20 --camera drop_cam");
  ASSERT_EQ(r.code, 0) << r.out;
  kv = probe(d / "trial.mp4");
  EXPECT_EQ(kv["nb_read_frames"], "10") << "0.5 s at 20 fps";
  EXPECT_EQ(kv["r_frame_rate"], "20/1");
  EXPECT_NEAR(std::stod(kv["duration"]), 0.5, 1e-6);
  EXPECT_TRUE(fs::exists(d / "snapshots.png"));
}

TEST(RenderCli, MissingEncoderIsAClearErrorAndTheOtherOutputsAreWritten) {
  const fs::path d = fresh_dir("noenc");
  CliResult r = cli("run " + drop() + " --set method=HOLD --set duration_s=0.3 --video --out " + d.string(),
                    "IMACATCH_FFMPEG=/nonexistent");
  SKIP_WITHOUT_RENDERER(r);
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("trial.mp4 not written"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("IMACATCH_FFMPEG=/nonexistent"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "metrics.json"));
  EXPECT_TRUE(fs::exists(d / "log.csv"));
  EXPECT_FALSE(fs::exists(d / "trial.mp4"));
  EXPECT_TRUE(fs::exists(d / "snapshots.png")) << "snapshots need no encoder";

  // No ffmpeg on PATH.
  const fs::path d2 = fresh_dir("nopath");
  r = cli("run " + drop() + " --set method=HOLD --set duration_s=0.3 --video --out " + d2.string(),
          "env -u IMACATCH_FFMPEG PATH=/nonexistent");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("no 'ffmpeg' on PATH"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d2 / "metrics.json"));
  EXPECT_TRUE(fs::exists(d2 / "log.csv"));
}

// track.mp4: one frame per 1/fps s of event time, at the sensor's size.
TEST(RenderTrackCli, TrackVideoHasOneFramePerPeriodOfEventTime) {
  const fs::path d = fresh_dir("track");
  const auto s = ip::sim::throw_yz();
  ip::EventCameraModel cam(s.camera, s.scene, s.events);
  cam.reset(s.ball(0.0), 0);
  {
    auto w = ip::make_event_writer(d / "throw.raw", s.camera.width, s.camera.height);
    std::vector<ip::Event> ev;
    for (int k = 1; k <= 400; ++k) {
      cam.step(s.ball(k * 1e-3), k * 1000, ev);
      w->write(ev);
    }
    w->finish();
  }
  std::int64_t t_first = -1, t_last = 0;
  {
    auto r = ip::open_event_file(d / "throw.raw");
    std::vector<ip::Event> buf(1 << 14);
    while (std::size_t n = r->read(buf)) {
      if (t_first < 0) t_first = buf[0].t;
      t_last = buf[n - 1].t;
    }
  }
  ASSERT_GE(t_first, 0);
  const CliResult r = cli("track '" + (d / "throw.raw").string() + "' --out '" + (d / "out").string() + "' --video --fps 50");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(d / "out/track.mp4")) << r.out;
  EXPECT_TRUE(fs::exists(d / "out/track.csv"));
  auto kv = probe(d / "out/track.mp4");
  // Frames at t_first + k * 20 ms while events remain, plus the final one.
  const long expected = (t_last - t_first) / 20000 + 1;
  EXPECT_EQ(kv["nb_read_frames"], std::to_string(expected));
  EXPECT_EQ(kv["width"], std::to_string(s.camera.width + s.camera.width % 2));
  EXPECT_EQ(kv["height"], std::to_string(s.camera.height + s.camera.height % 2));
}
