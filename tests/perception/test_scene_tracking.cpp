// PUCK on generated recordings (events simulate) with exact truth, scored as `imacatch track
// --truth` does: acquisition within 50 ms of the ball entering the view, >= 95 % of the samples
// within 10 px, and the loss reported while the ball is occluded. Grid: 640x480 and 1280x720,
// background activity 0.1 and 1 Hz per pixel, radii 5-40 px, two contrast thresholds (event
// densities), hot pixels, a distractor rising to the ball and an occlusion until the end.
#include "imacatch/perception/puck_pipeline.hpp"
#include "imacatch/perception/synthetic_recording.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace ip = imacatch::perception;

namespace {

struct Outcome {
  ip::TrackScore score;
  double kev_per_s = 0.0;
};

Outcome track(const ip::SyntheticRecordingSpec& s) {
  std::vector<ip::TrackPoint> track;
  ip::PipelineSettings pipe;
  pipe.threaded = false;
  ip::PuckPipeline tracker(s.width, s.height, {}, {}, pipe, [&](const ip::TrackOutput& o) {
    if (o.estimate.valid()) track.push_back({static_cast<double>(o.estimate.t_us) * 1e-6, o.estimate.u, o.estimate.v});
  });
  std::size_t events = 0;
  const auto truth = ip::simulate_recording(s, [&](std::span<const ip::Event> ev) {
    events += ev.size();
    tracker.push(ev);
  });
  tracker.finish();
  return {ip::score_track(track, truth), static_cast<double>(events) / s.duration_s * 1e-3};
}

ip::SyntheticRecordingSpec spec(int w, int h, double background_hz, double radius) {
  ip::SyntheticRecordingSpec s;
  s.width = w;
  s.height = h;
  s.radius_px = radius;
  s.t_enter_s = 0.02;
  s.duration_s = 0.15;  // scored samples from 0.07 s (entry + 50 ms) on
  s.camera.noise_rate_hz = background_hz;
  s.camera.seed = 11;
  return s;
}

void expect_tracked(const ip::SyntheticRecordingSpec& s, const char* what) {
  const Outcome o = track(s);
  const ip::TrackScore& c = o.score;
  std::printf("[%s %dx%d bg %.1f Hz r %.0f px C %.2f] %.0f kev/s acquisition %.1f ms within10 %.3f (%zu samples) "
              "occluded-tracked %.3f (%zu)\n",
              what, s.width, s.height, s.camera.noise_rate_hz, s.radius_px, s.camera.contrast_on, o.kev_per_s,
              c.acquisition_s * 1e3, c.within_fraction, c.samples, c.occluded_tracked_fraction, c.occluded_samples);
  EXPECT_GE(c.acquisition_s, 0.0) << what;
  EXPECT_LE(c.acquisition_s, 0.05) << what;
  EXPECT_GE(c.within_fraction, 0.95) << what;
  EXPECT_GT(c.samples, 50u) << what;
  EXPECT_LE(c.occluded_tracked_fraction, 0.05) << what;
}

void grid(int w, int h, double background_hz) {
  for (const double r : {5.0, 10.0, 20.0, 40.0}) expect_tracked(spec(w, h, background_hz, r), "grid");
}

}  // namespace

TEST(SceneTracking, Vga_Background0p1Hz) { grid(640, 480, 0.1); }
TEST(SceneTracking, Vga_Background1Hz) { grid(640, 480, 1.0); }
TEST(SceneTracking, Hd_Background0p1Hz) { grid(1280, 720, 0.1); }
TEST(SceneTracking, Hd_Background1Hz) { grid(1280, 720, 1.0); }

TEST(SceneTracking, DenserEdgesAndHotPixels) {
  for (const double r : {8.0, 30.0}) {
    auto s = spec(640, 480, 0.5, r);
    s.camera.contrast_on = s.camera.contrast_off = 0.15;  // ~1.7x the events per edge
    s.camera.hot_pixels = 300;                            // 0.1 % of the pixels at 50 Hz
    expect_tracked(s, "dense+hot");
  }
}

TEST(SceneTracking, DistractorAndOcclusionReportLoss) {
  // The basket (a rectangle) rises to the ball, which is hidden from 0.12 s to the end (caught):
  // the tracker must neither follow the rectangle nor keep the ball's footprint.
  for (const auto& [w, h, r] : {std::tuple{640, 480, 10.0}, std::tuple{640, 480, 25.0}, std::tuple{1280, 720, 15.0}}) {
    auto s = spec(w, h, 0.3, r);
    s.duration_s = 0.22;
    s.distractor_w_px = 4 * r + 60;
    s.distractor_h_px = 2 * r + 30;
    s.meet_s = 0.12;
    s.occlusion_start_s = 0.12;
    s.occlusion_end_s = 1.0;
    const Outcome o = track(s);
    std::printf("[occlusion %dx%d r %.0f] acquisition %.1f ms within10 %.3f occluded-tracked %.3f (%zu samples)\n", w,
                h, r, o.score.acquisition_s * 1e3, o.score.within_fraction, o.score.occluded_tracked_fraction,
                o.score.occluded_samples);
    EXPECT_GT(o.score.occluded_samples, 40u);
    EXPECT_LE(o.score.occluded_tracked_fraction, 0.05);
    EXPECT_GE(o.score.within_fraction, 0.95);
    EXPECT_TRUE(o.score.success);
  }
}
