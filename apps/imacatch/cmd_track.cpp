// `imacatch track FILE --out DIR [--radius-px R]`: EROS + PUCK over an event recording; writes
// DIR/track.csv (t_s,u_px,v_px; t_s = seconds since the file's first event; one row per tracker
// output that has a position, i.e. while tracking or coasting) and DIR/eros.png (the final EROS
// surface with the track in red and the last estimate in green), plus DIR/track_info.json.
#include "command_registry.hpp"

#include "imacatch/perception/event_reader.hpp"
#include "imacatch/perception/png_image.hpp"
#include "imacatch/perception/puck_pipeline.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

namespace {

using namespace imacatch::perception;
namespace fs = std::filesystem;

struct TrackOptions {
  std::string file, out;
  double radius_px = 0.0;
  int roi_px = 10;
  std::int64_t period_us = 250;
  bool single_thread = false;
  bool original = false;
};

void run_track(const TrackOptions& o) {
  auto reader = open_event_file(o.file);
  int W = reader->info().width, H = reader->info().height;
  if (W <= 0 || H <= 0) {  // no geometry in the header: bounds from one pass
    int xm = 0, ym = 0;
    std::vector<Event> buf(1 << 16);
    while (std::size_t n = reader->read(buf))
      for (std::size_t i = 0; i < n; ++i) xm = std::max<int>(xm, buf[i].x), ym = std::max<int>(ym, buf[i].y);
    W = xm + 1;
    H = ym + 1;
    reader = open_event_file(o.file);
  }
  PuckSettings ps;
  ps.radius_px = o.radius_px;
  ps.roi_px = o.roi_px;
  if (o.original) {
    ps.recency = false;
    ps.motion_prediction = false;
    ps.lost_confidence = 0.0;
  }
  PipelineSettings pipe;
  pipe.period_us = o.period_us;
  pipe.threaded = !o.single_thread;
  std::vector<TrackOutput> outs;
  outs.reserve(1 << 16);
  PuckPipeline tracker(W, H, {}, ps, pipe, [&](const TrackOutput& t) { outs.push_back(t); });
  std::vector<Event> buf(1 << 16);
  std::int64_t t_first = 0;
  std::uint64_t events = 0;
  while (std::size_t n = reader->read(buf)) {
    if (events == 0) t_first = buf[0].t;
    events += n;
    tracker.push(std::span<const Event>(buf.data(), n));
  }
  tracker.finish();
  fs::create_directories(o.out);
  const fs::path csv = fs::path(o.out) / "track.csv";
  std::ofstream f(csv);
  if (!f) throw imacatch::app::CommandError(csv.string() + ": cannot open for writing");
  f << "t_s,u_px,v_px\n";
  char line[96];
  std::size_t rows = 0;
  double radius = 0.0;
  for (const auto& t : outs) {
    if (!t.estimate.valid()) continue;
    std::snprintf(line, sizeof line, "%.6f,%.3f,%.3f\n", static_cast<double>(t.estimate.t_us - t_first) * 1e-6,
                  t.estimate.u, t.estimate.v);
    f << line;
    ++rows;
    radius = t.estimate.radius_px;
  }
  if (!f) throw imacatch::app::CommandError(csv.string() + ": write failed");
  RgbImage img = eros_image(tracker.eros());
  const TrackOutput* prev = nullptr;
  for (const auto& t : outs) {
    if (!t.estimate.valid()) {
      prev = nullptr;
      continue;
    }
    if (prev) img.line(prev->estimate.u, prev->estimate.v, t.estimate.u, t.estimate.v, 255, 0, 0);
    prev = &t;
  }
  if (prev) img.circle(prev->estimate.u, prev->estimate.v, std::max(2.0, prev->estimate.radius_px), 0, 255, 0);
  write_png(fs::path(o.out) / "eros.png", img);
  std::vector<double> lat;
  for (const auto& t : outs) lat.push_back(t.latency_ns * 1e-3);
  std::sort(lat.begin(), lat.end());
  nlohmann::json j;
  j["file"] = o.file;
  j["width"] = W;
  j["height"] = H;
  j["events"] = events;
  j["ticks"] = outs.size();
  j["rows"] = rows;
  j["radius_px"] = radius;
  j["period_us"] = o.period_us;
  j["threads"] = o.single_thread ? 1 : 2;
  j["median_latency_us"] = lat.empty() ? 0.0 : lat[lat.size() / 2];
  std::ofstream(fs::path(o.out) / "track_info.json") << j.dump(2) << "\n";
  std::cerr << "tracked " << events << " events: " << rows << " rows -> " << csv.string() << "\n";
}

void setup(CLI::App& sub) {
  auto* o = new TrackOptions;  // lives for the process (CLI11 binds by reference)
  sub.add_option("FILE", o->file, "event recording (EVT 2.0/3.0 RAW, DAT, YARP data.log, text)")->required();
  sub.add_option("--out", o->out, "output directory")->required();
  sub.add_option("--radius-px", o->radius_px, "ball radius in pixels (default: picked at detection)");
  sub.add_option("--roi-px", o->roi_px, "search half-width around the prediction (default 10)");
  sub.add_option("--period-us", o->period_us, "tracker tick in event time, µs (default 250 = 4 kHz)");
  sub.add_flag("--single-thread", o->single_thread, "run EROS and PUCK on one thread (same output)");
  sub.add_flag("--original", o->original, "the original PUCK (raw EROS, no prediction, no loss detection)");
  sub.callback([o] {
    try {
      run_track(*o);
    } catch (const FormatError& e) {
      throw imacatch::app::CommandError(e.what());
    } catch (const imacatch::app::CommandError&) {
      throw;
    } catch (const std::exception& e) {
      throw imacatch::app::CommandError(o->file + ": " + e.what());
    }
  });
}

const imacatch::app::CommandRegistrar reg{"track", "Track a ball in an event recording (EROS + PUCK)", &setup};

}  // namespace
