// Conformance of the readers on the real recordings in ../shared/data/events (facts from its
// README), and writer -> reader round trips for every format.
#include "imacatch/perception/event_reader.hpp"
#include "imacatch/perception/event_writer.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

namespace ip = imacatch::perception;

namespace {

struct Facts {
  std::uint64_t events = 0, on = 0, off = 0;
  std::int64_t t_min = INT64_MAX, t_max = INT64_MIN, t_first = 0, t_last = 0;
  int x_min = 65535, x_max = -1, y_min = 65535, y_max = -1;
};

Facts scan(ip::EventReader& r, std::vector<ip::Event>* keep = nullptr) {
  Facts f;
  std::vector<ip::Event> buf(4096);
  while (std::size_t n = r.read(buf)) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto& e = buf[i];
      if (f.events == 0) f.t_first = e.t;
      f.t_last = e.t;
      ++f.events;
      (e.p ? f.on : f.off) += 1;
      f.t_min = std::min(f.t_min, e.t);
      f.t_max = std::max(f.t_max, e.t);
      f.x_min = std::min<int>(f.x_min, e.x);
      f.x_max = std::max<int>(f.x_max, e.x);
      f.y_min = std::min<int>(f.y_min, e.y);
      f.y_max = std::max<int>(f.y_max, e.y);
    }
    if (keep) keep->insert(keep->end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return f;
}

std::filesystem::path data_file(const char* name) { return imacatch::test::shared_dir() / "data" / "events" / name; }

#define REQUIRE_DATA(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "recording missing: " << (path)

}  // namespace

TEST(EventFormats, Evt2Gen3MatchesReadme) {
  const auto path = data_file("evt2_gen3_640x480.raw");
  REQUIRE_DATA(path);
  auto r = ip::open_event_file(path);
  EXPECT_EQ(r->info().format, ip::EventFormat::evt2);
  EXPECT_EQ(r->info().width, 640);
  EXPECT_EQ(r->info().height, 480);
  const Facts f = scan(*r);
  EXPECT_EQ(f.events, 539481u);
  EXPECT_EQ(f.on, 367855u);
  EXPECT_EQ(f.off, 171626u);
  EXPECT_EQ(f.t_min, 1317888);
  EXPECT_EQ(f.t_max, 1367888);
  EXPECT_EQ(f.x_min, 60);
  EXPECT_EQ(f.x_max, 599);
  EXPECT_EQ(f.y_min, 18);
  EXPECT_EQ(f.y_max, 475);
}

TEST(EventFormats, Evt2Gen3HasReadmeTimeHighCount) {
  const auto path = data_file("evt2_gen3_640x480.raw");
  REQUIRE_DATA(path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ip::StreamInfo info;
  auto r = ip::open_event_memory(bytes);
  const std::size_t start = r->info().header_bytes;
  ASSERT_EQ((bytes.size() - start) % 4, 0u);
  std::size_t th = 0;
  for (std::size_t i = start; i < bytes.size(); i += 4)
    if ((static_cast<unsigned char>(bytes[i + 3]) >> 4) == 0x8) ++th;
  EXPECT_EQ(th, 3126u);
}

TEST(EventFormats, Evt3Gen41MatchesReadme) {
  const auto path = data_file("evt3_gen41_1280x720.raw");
  REQUIRE_DATA(path);
  auto r = ip::open_event_file(path);
  EXPECT_EQ(r->info().format, ip::EventFormat::evt3);
  EXPECT_EQ(r->info().width, 1280);
  EXPECT_EQ(r->info().height, 720);
  const Facts f = scan(*r);
  EXPECT_EQ(f.events, 219596u);
  EXPECT_EQ(f.x_min, 0);
  EXPECT_EQ(f.x_max, 1279);
  EXPECT_EQ(f.y_min, 0);
  EXPECT_EQ(f.y_max, 719);
  EXPECT_GE(f.t_min, 0);
  EXPECT_LT(f.t_max - f.t_min, 10'000'000);  // a short sample: no spurious wraps
}

TEST(EventFormats, DatNcarsMatchesReadme) {
  const auto path = data_file("ncars_sample.dat");
  REQUIRE_DATA(path);
  auto r = ip::open_event_file(path);
  EXPECT_EQ(r->info().format, ip::EventFormat::dat);
  const Facts f = scan(*r);
  EXPECT_EQ(f.events, 2009u);
  EXPECT_EQ(f.t_min, 0);
  EXPECT_EQ(f.t_max, 99952);
  EXPECT_EQ(f.t_first, 0);
  EXPECT_EQ(f.t_last, 99952);
}

namespace {

std::vector<ip::Event> synthetic_events(std::size_t n, int w, int h) {
  std::vector<ip::Event> ev(n);
  std::uint64_t s = 12345;
  std::int64_t t = 17;
  for (auto& e : ev) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    t += static_cast<std::int64_t>((s >> 33) % 97);  // spans many TIME_HIGH words
    e.t = t;
    e.x = static_cast<std::uint16_t>((s >> 20) % static_cast<std::uint64_t>(w));
    e.y = static_cast<std::uint16_t>((s >> 44) % static_cast<std::uint64_t>(h));
    e.p = static_cast<std::uint8_t>((s >> 60) & 1u);
  }
  return ev;
}

void expect_same(const std::vector<ip::Event>& a, const std::vector<ip::Event>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t, b[i].t) << i;
    ASSERT_EQ(a[i].x, b[i].x) << i;
    ASSERT_EQ(a[i].y, b[i].y) << i;
    ASSERT_EQ(a[i].p, b[i].p) << i;
  }
}

std::string write_to_string(bool evt2, const std::vector<ip::Event>& ev, int w, int h) {
  auto os = std::make_unique<std::ostringstream>(std::ios::binary);
  auto* raw = os.get();
  auto wr = evt2 ? ip::make_evt2_writer(std::move(os), w, h) : ip::make_text_writer(std::move(os));
  wr->write(ev);
  wr->finish();
  return raw->str();
}

}  // namespace

TEST(EventFormats, Evt2RoundTrip) {
  const auto ev = synthetic_events(300000, 640, 480);
  const std::string bytes = write_to_string(true, ev, 640, 480);
  auto r = ip::open_event_memory(bytes);
  EXPECT_EQ(r->info().format, ip::EventFormat::evt2);
  EXPECT_EQ(r->info().width, 640);
  EXPECT_EQ(r->info().height, 480);
  std::vector<ip::Event> back;
  scan(*r, &back);
  expect_same(ev, back);
}

TEST(EventFormats, TextRoundTrip) {
  const auto ev = synthetic_events(100000, 1280, 720);
  const std::string text = write_to_string(false, ev, 0, 0);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 100000);
  auto r = ip::open_event_memory(text);
  EXPECT_EQ(r->info().format, ip::EventFormat::text_us);
  std::vector<ip::Event> back;
  scan(*r, &back);
  expect_same(ev, back);
}

TEST(EventFormats, RealFilesRoundTripThroughEvt2AndText) {
  for (const char* name : {"evt2_gen3_640x480.raw", "evt3_gen41_1280x720.raw", "ncars_sample.dat"}) {
    const auto path = data_file(name);
    REQUIRE_DATA(path);
    auto r = ip::open_event_file(path);
    std::vector<ip::Event> ev;
    scan(*r, &ev);
    // EVT 2.0 needs non-decreasing t >> 6: true for these recordings.
    const std::string raw = write_to_string(true, ev, r->info().width, r->info().height);
    std::vector<ip::Event> back;
    auto r2 = ip::open_event_memory(raw);
    scan(*r2, &back);
    expect_same(ev, back);
    const std::string txt = write_to_string(false, ev, 0, 0);
    back.clear();
    auto r3 = ip::open_event_memory(txt);
    scan(*r3, &back);
    expect_same(ev, back);
  }
}

TEST(EventFormats, RpgTextSecondsAreMicroseconds) {
  const std::string text = "# RPG events.txt\n0.000000000 10 20 1\n0.003811000 96 133 0\n1.0000005 1 2 1\n";
  auto r = ip::open_event_memory(text);
  EXPECT_EQ(r->info().format, ip::EventFormat::rpg_text);
  std::vector<ip::Event> ev;
  scan(*r, &ev);
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0].t, 0);
  EXPECT_EQ(ev[1].t, 3811);
  EXPECT_EQ(ev[1].x, 96);
  EXPECT_EQ(ev[1].y, 133);
  EXPECT_EQ(ev[1].p, 0);
  EXPECT_EQ(ev[2].t, 1000001);  // rounded to the nearest µs
}

TEST(EventFormats, YarpLogPacketsAndWrap) {
  auto addr = [](int x, int y, int p, int ch) { return (ch << 22) | (y << 12) | (x << 1) | p; };
  std::ostringstream s;
  s << "0 1557917472.171312 AE (1250 " << addr(10, 20, 1, 0) << " 2500 " << addr(303, 239, 0, 1) << ")\n";
  s << "1 1557917472.171400 IMUS (1 2 3)\n";
  s << "2 1557917472.171500 AE (" << ((1 << 30) - 125) << " " << addr(5, 6, 1, 0) << " 125 " << addr(7, 8, 0, 0)
    << ")\n";
  auto r = ip::open_event_memory(s.str());
  EXPECT_EQ(r->info().format, ip::EventFormat::yarp_log);
  std::vector<ip::Event> ev;
  scan(*r, &ev);
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(ev[0].t, 100);  // 1250 ticks * 80 ns
  EXPECT_EQ(ev[0].x, 10);
  EXPECT_EQ(ev[0].y, 20);
  EXPECT_EQ(ev[0].p, 1);
  EXPECT_EQ(ev[1].t, 200);
  EXPECT_EQ(ev[1].x, 303);
  EXPECT_EQ(ev[1].y, 239);
  EXPECT_EQ(ev[1].p, 0);
  EXPECT_EQ(ev[2].t, ((1ll << 30) - 125) * 2 / 25);
  EXPECT_EQ(ev[3].t, ((1ll << 30) + 125) * 2 / 25);  // unwrapped
  EXPECT_EQ(ev[3].x, 7);
}

TEST(EventFormats, Evt3SyntheticVectorsAndWrap) {
  std::string b = "% evt 3.0\n% format EVT3;height=720;width=1280\n% end\n";
  auto put = [&](unsigned w) {
    b.push_back(static_cast<char>(w & 0xFF));
    b.push_back(static_cast<char>(w >> 8));
  };
  put(0x8000 | 4095);  // TIME_HIGH 4095
  put(0x6000 | 7);     // TIME_LOW 7
  put(0x0000 | 100);   // ADDR_Y 100
  put(0x2000 | 0x800 | 50);  // ADDR_X 50, ON
  put(0x3000 | 200);         // VECT_BASE_X 200, OFF
  put(0x4000 | 0x801);       // VECT_12: 200, 211
  put(0x5000 | 0x03);        // VECT_8: 212, 213
  put(0x8000 | 1);           // TIME_HIGH wraps
  put(0x6000 | 0);
  put(0x2000 | 1279);
  auto r = ip::open_event_memory(b);
  std::vector<ip::Event> ev;
  scan(*r, &ev);
  ASSERT_EQ(ev.size(), 6u);
  const std::int64_t t0 = (4095 << 12) | 7;
  EXPECT_EQ(ev[0].t, t0);
  EXPECT_EQ(ev[0].x, 50);
  EXPECT_EQ(ev[0].p, 1);
  EXPECT_EQ(ev[1].x, 200);
  EXPECT_EQ(ev[2].x, 211);
  EXPECT_EQ(ev[3].x, 212);
  EXPECT_EQ(ev[4].x, 213);
  EXPECT_EQ(ev[4].p, 0);
  EXPECT_EQ(ev[5].t, (1ll << 24) + (1 << 12));
  EXPECT_EQ(ev[5].y, 100);
}
