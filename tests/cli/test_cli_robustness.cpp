// issue 15 end to end: each numbered case of "no lost data and no silent wrong answers from the
// CLI" drives the built imacatch binary and checks the exit code (command_registry.hpp ExitCode),
// the message, that no partial or temporary output is left, and that no input is changed.
// (Case 8, `qp solve`, is tested with the QP block.)
#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Result {
  int code;         // exit code; 128 + signal when killed by a signal
  std::string out;  // stdout and stderr
};

// Runs a shell command line; stdout and stderr captured together.
Result sh(const std::string& command) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  if (WIFEXITED(status)) return {WEXITSTATUS(status), out};
  return {WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1, out};
}

// The binary under test: this build's, or $IMACATCH_TEST_CLI (to run the cases against another
// build, e.g. to see each fail on a checkout without the fixes).
std::string cli_path() {
  const char* other = std::getenv("IMACATCH_TEST_CLI");
  return other && *other ? std::string(other) : std::string(IMACATCH_CLI);
}

Result imacatch(const std::string& args) { return sh(cli_path() + " " + args); }

// A single-quoted shell word (built by appending: GCC 12 -Wrestrict misfires on "'" + string&&).
std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("imacatch_cli15_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The comma-separated cells of a CSV line (an empty last cell kept).
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells(1);
  for (const char c : line) {
    if (c == ',') cells.emplace_back();
    else cells.back() += c;
  }
  return cells;
}

std::string joined(const std::vector<std::string>& cells) {
  std::string s;
  for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  return s;
}

// Every file below dir (relative names, sorted).
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

// True when some file below dir looks like an unfinished output (".tmp" in its name).
bool has_temporaries(const fs::path& dir) {
  for (const auto& f : files_in(dir))
    if (f.find(".tmp") != std::string::npos) return true;
  return false;
}

const std::string kDrop = (imacatch::test::config_dir() / "drop-1d.yaml").string();
// A short trial: measurements straight from the simulator, 0.4 s (the ball lands at ~0.35 s).
const std::string kFast = " --set perception.mode=direct --set duration_s=0.4";

// A small imacatch text event recording ("t_us x y p"): a dot moving right across a 48 x 32 view.
std::string event_text(int events) {
  std::string s;
  for (int i = 0; i < events; ++i) {
    s += std::to_string(i * 50) + " " + std::to_string(8 + (i / 40) % 32) + " " + std::to_string(10 + i % 12) + " " +
         std::to_string(i % 2) + "\n";
  }
  return s;
}

// A stand-in for ffmpeg ($IMACATCH_FFMPEG): writes 48 bytes to its output (the last argument),
// as a real encoder does before it has a complete file, then `action`.
fs::path fake_ffmpeg(const fs::path& dir, const std::string& action) {
  const fs::path p = dir / "fake_ffmpeg.sh";
  write(p, "#!/bin/sh\nfor a; do out=\"$a\"; done\nhead -c 48 /dev/zero > \"$out\"\n" + action + "\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

// ------------------------------------------------------------------------------------------
// 1. In-place conversion is refused and the recording survives.
TEST(Issue15Cli, Case1InPlaceConversionIsRefused) {
  const fs::path d = scratch("c1");
  const std::string rec = event_text(500);
  write(d / "rec.txt", rec);
  fs::create_hard_link(d / "rec.txt", d / "link.txt");
  for (const fs::path& out : {d / "rec.txt", d / "." / "rec.txt", d / "link.txt"}) {
    const Result r = imacatch("events convert " + q(d / "rec.txt") + " " + q(out));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("is the input file"), std::string::npos) << r.out;
    EXPECT_EQ(read(d / "rec.txt"), rec);
  }
  EXPECT_EQ(files_in(d), (std::vector<std::string>{"link.txt", "rec.txt"}));
}

// 2. A failed or interrupted command leaves no partial output (and no temporary).
TEST(Issue15Cli, Case2TruncatedInputLeavesNoOutput) {
  const fs::path d = scratch("c2_events");
  const std::string rec = event_text(3000) + "12345 7\n";  // the last line is cut short
  write(d / "cut.txt", rec);
  const Result r = imacatch("events convert " + q(d / "cut.txt") + " " + q(d / "out.raw"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("cut.txt"), std::string::npos) << r.out;
  EXPECT_EQ(files_in(d), std::vector<std::string>{"cut.txt"});
  EXPECT_EQ(read(d / "cut.txt"), rec);
}

TEST(Issue15Cli, Case2FailedRunAndCompareLeaveNoTemporaries) {
  const fs::path d = scratch("c2_run");
  fs::create_directories(d / "run" / "log.csv");  // log.csv cannot be replaced: a directory
  const Result r = imacatch("run " + kDrop + kFast + " --out " + q(d / "run"));
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_NE(r.out.find("log.csv"), std::string::npos) << r.out;
  EXPECT_FALSE(has_temporaries(d / "run")) << r.out;
  fs::create_directories(d / "cmp" / "table.md");
  const Result c = imacatch("compare " + kDrop + kFast + " --methods HOLD --jobs 1 --out " + q(d / "cmp"));
  EXPECT_EQ(c.code, 4) << c.out;
  EXPECT_NE(c.out.find("table.md"), std::string::npos) << c.out;
  EXPECT_FALSE(has_temporaries(d / "cmp")) << c.out;
}

TEST(Issue15Cli, Case2FailedOrKilledVideoLeavesNoMp4) {
  const fs::path d = scratch("c2_video");
  write(d / "rec.txt", event_text(4000));
  {  // the encoder fails after writing the start of the file
    const fs::path ff = fake_ffmpeg(d, "exit 1");
    const Result r = sh("IMACATCH_FFMPEG=" + q(ff) + " " + cli_path() + " track " + q(d / "rec.txt") +
                        " --video --out " + q(d / "fail"));
    EXPECT_EQ(r.code, 4) << r.out;
    EXPECT_NE(r.out.find("track.mp4 not written"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(d / "fail" / "track.csv"));
    EXPECT_FALSE(fs::exists(d / "fail" / "track.mp4"));
    EXPECT_FALSE(has_temporaries(d / "fail"));
  }
  {  // imacatch is killed (SIGTERM) while encoding
    const fs::path ff = fake_ffmpeg(d, "kill -TERM $PPID\nexec sleep 5");
    const Result r = sh("IMACATCH_FFMPEG=" + q(ff) + " " + cli_path() + " track " + q(d / "rec.txt") +
                        " --video --out " + q(d / "kill"));
    EXPECT_EQ(r.code, 130) << r.out;
    EXPECT_FALSE(fs::exists(d / "kill" / "track.mp4"));
    EXPECT_FALSE(has_temporaries(d / "kill"));
    // The same for run --video (a replay through the renderer, then the encoder).
    const Result v = sh("IMACATCH_FFMPEG=" + q(ff) + " " + cli_path() + " run " + kDrop + kFast + " --video --out " +
                        q(d / "run"));
    if (v.out.find("no renderer") != std::string::npos) GTEST_SKIP() << "no OpenGL context: " << v.out;
    EXPECT_EQ(v.code, 130) << v.out;
    EXPECT_TRUE(fs::exists(d / "run" / "metrics.json"));
    EXPECT_FALSE(fs::exists(d / "run" / "trial.mp4"));
    EXPECT_FALSE(has_temporaries(d / "run"));
  }
}

// 3. A scenario path that is a folder, an empty file or only comments is refused.
TEST(Issue15Cli, Case3ScenarioWithoutKeysIsRefused) {
  const fs::path d = scratch("c3");
  fs::create_directories(d / "folder.yaml");
  write(d / "empty.yaml", "");
  write(d / "comments.yaml", "# a scenario\n\n   # nothing else\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"folder.yaml", "not a regular file"}, {"empty.yaml", "no keys"}, {"comments.yaml", "no keys"}};
  for (const auto& [file, message] : cases) {
    const Result r = imacatch("run " + q(d / file) + kFast + " --out " + q(d / "out"));
    EXPECT_EQ(r.code, 2) << file << ": " << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << file << ": " << r.out;
    EXPECT_FALSE(fs::exists(d / "out")) << file;
  }
}

// 4. The scenario name cannot steer the default output folder out of out/.
TEST(Issue15Cli, Case4ScenarioNameIsSanitisedInTheOutputPath) {
  const fs::path base = scratch("c4");
  const fs::path work = base / "work";
  fs::create_directories(work);
  write(work / "evil.yaml", "scenario: ../../etc\n");
  const Result r = sh("cd " + q(work) + " && " + cli_path() + " run evil.yaml" + kFast);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(base / "etc")) << r.out;  // work/out/../../etc
  EXPECT_TRUE(fs::exists(work / "out" / "___.._etc" / "metrics.json")) << r.out;
}

// 5. Negative seeds are refused (not wrapped), range errors are short, --set errors name --set.
TEST(Issue15Cli, Case5SignedSeedsShortRangesAndSetLocations) {
  const fs::path d = scratch("c5");
  for (const std::string& cmd : {"sweep " + kDrop + " --trials 2 --seed -1 --out " + q(d / "sweep"),
                                 "learn " + q(d / "none") + " --out " + q(d / "m.json") + " --seed -1",
                                 "demos generate --out " + q(d / "demos") + " --seed -1"}) {
    const Result r = imacatch(cmd);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("'-1' is negative"), std::string::npos) << r.out;
  }
  EXPECT_TRUE(files_in(d).empty());
  const Result n = imacatch("plan " + kDrop + " --noise-m -1");
  EXPECT_EQ(n.code, 1) << n.out;
  EXPECT_NE(n.out.find("-1 is out of range [0, 0.5]"), std::string::npos) << n.out;
  EXPECT_LT(n.out.size(), 400u) << n.out;  // no 300-digit bound
  const Result s = imacatch("plan " + kDrop + " --set duration_s=1e9");
  EXPECT_EQ(s.code, 2) << s.out;
  EXPECT_NE(s.out.find("duration_s: 1e9 is out of range [0.01, 60] (from --set duration_s=1e9)"), std::string::npos)
      << s.out;
  EXPECT_EQ(s.out.find("line 1, column 1"), std::string::npos) << s.out;
}

// 6. Sizes have upper bounds with the reason; sweeps check their seeds first and fail loudly.
TEST(Issue15Cli, Case6SizesAreBoundedAndSweepsFailLoudly) {
  const fs::path d = scratch("c6");
  write(d / "rec.txt", event_text(500));
  const Result big = imacatch("track " + q(d / "rec.txt") + " --radius-px 300 --out " + q(d / "t1"));
  EXPECT_EQ(big.code, 1) << big.out;
  EXPECT_NE(big.out.find("300 is out of range [0, 200]: the ring template"), std::string::npos) << big.out;
  const Result fit = imacatch("track " + q(d / "rec.txt") + " --radius-px 100 --out " + q(d / "t2"));
  EXPECT_EQ(fit.code, 1) << fit.out;
  EXPECT_NE(fit.out.find("larger than half the 21x22 sensor (10.5 px)"), std::string::npos) << fit.out;
  // (a shard of 1 in 10^6 keeps a mistakenly accepted run short)
  const Result many = imacatch("sweep " + kDrop + kFast + " --trials 2000000 --shard 0/1000000 --seed 1 --out " + q(d / "s1"));
  EXPECT_EQ(many.code, 1) << many.out;
  EXPECT_NE(many.out.find("2000000 is out of range [1, 1e+06]: records are kept in memory"), std::string::npos)
      << many.out;
  const Result seeds = imacatch("sweep " + kDrop + kFast + " --trials 3 --seed 999999999999 --out " + q(d / "s2"));
  EXPECT_EQ(seeds.code, 1) << seeds.out;
  EXPECT_NE(seeds.out.find("beyond the largest seed"), std::string::npos) << seeds.out;
  EXPECT_FALSE(fs::exists(d / "s1"));
  EXPECT_FALSE(fs::exists(d / "s2"));
  // Every trial throws (no such camera): the rows are written, the exit code says so.
  const Result errors = imacatch("sweep " + kDrop + " --set duration_s=0.4 --set perception.camera=nope --trials 2 "
                                 "--seed 1 --jobs 1 --out " + q(d / "s3"));
  EXPECT_EQ(errors.code, 3) << errors.out;
  EXPECT_NE(errors.out.find("2 of 2 trials are error rows"), std::string::npos) << errors.out;
  EXPECT_TRUE(fs::exists(d / "s3" / "trials.csv"));
}

// 7. Flags get the checks of their YAML key.
TEST(Issue15Cli, Case7FlagsAreCheckedLikeTheirYamlKeys) {
  const fs::path d = scratch("c7");
  const Result rate = imacatch("plan " + kDrop + " --rate-hz 1e-9");
  EXPECT_EQ(rate.code, 1) << rate.out;
  EXPECT_NE(rate.out.find("1e-9 is out of range [1, 1000]: the scenario key perception.rate_hz's range"),
            std::string::npos)
      << rate.out;
  const Result height = imacatch("plan " + kDrop + " --catch-height -1");
  EXPECT_EQ(height.code, 1) << height.out;
  EXPECT_NE(height.out.find("-1 is out of range [0, 2]"), std::string::npos) << height.out;
  write(d / "rec.txt", event_text(500));
  const Result nan = imacatch("track " + q(d / "rec.txt") + " --radius-px nan --out " + q(d / "t"));
  EXPECT_EQ(nan.code, 1) << nan.out;
  EXPECT_NE(nan.out.find("'nan' is not a finite number"), std::string::npos) << nan.out;
  EXPECT_FALSE(fs::exists(d / "t"));
}

// 9. Learned models are checked; duplicate YAML keys and non-finite forces are errors.
TEST(Issue15Cli, Case9AbsurdEmgGivesNoModel) {
  const fs::path d = scratch("c9_emg");
  ASSERT_EQ(imacatch("demos generate --trials 4 --out " + q(d / "demos")).code, 0);
  // emg_p = 1e12 in every row of one trial (an EMG channel that is not normalised).
  const fs::path f = d / "demos" / "trial_01.csv";
  std::istringstream in(read(f));
  std::string out, line;
  int emg = -1;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') {
      std::vector<std::string> cells = cells_of(line);
      if (emg < 0) {
        emg = static_cast<int>(std::find(cells.begin(), cells.end(), "emg_p") - cells.begin());
      } else {
        cells[static_cast<std::size_t>(emg)] = "1e12";
      }
      line = joined(cells);
    }
    out += line + "\n";
  }
  write(f, out);
  const Result r = imacatch("learn " + q(d / "demos") + " --out " + q(d / "m.json"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("N/m, the range of a human arm"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "m.json"));
  EXPECT_EQ(read(f), out);
}

TEST(Issue15Cli, Case9OutOfRangeModelIsRefusedByRun) {
  const fs::path d = scratch("c9_model");
  json m = json::parse(read(imacatch::test::model_dir() / "stiffness_gmr.json"));
  for (auto& mean : m["gmm"]["means"])
    for (std::size_t i = 1; i < mean.size(); ++i) mean[i] = mean[i].get<double>() * 100.0;  // K x 10^4
  write(d / "bad.json", m.dump());
  const Result r = imacatch("run " + kDrop + kFast + " --method VM-VIC --set poc.stiffness_model=" +
                            q(d / "bad.json") + " --out " + q(d / "out"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.json: the learned stiffness"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "out" / "metrics.json"));
}

TEST(Issue15Cli, Case9DuplicateYamlKeysAreRefused) {
  const fs::path d = scratch("c9_dup");
  write(d / "dup.yaml", "scenario: dup\nball:\n  mass_kg: 0.1\n  mass_kg: 0.5\n");
  const Result r = imacatch("plan " + q(d / "dup.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("dup.yaml:4: ball.mass_kg: duplicate key, first at line 3"), std::string::npos) << r.out;
}

TEST(Issue15Cli, Case9AndCase10MetricsRejectsNonFiniteForcesAndNamesTheTrial) {
  const fs::path d = scratch("c9_metrics");
  const Result run = imacatch("run " + kDrop + kFast + " --method HOLD --seed 7 --out " + q(d / "run"));
  ASSERT_EQ(run.code, 0) << run.out;
  const Result ok = imacatch("metrics " + q(d / "run" / "log.csv"));
  ASSERT_EQ(ok.code, 0) << ok.out;
  const json mj = json::parse(ok.out.substr(ok.out.find('{')));
  EXPECT_EQ(mj.at("scenario"), "drop-1d");
  EXPECT_EQ(mj.at("method"), "HOLD");
  EXPECT_EQ(mj.at("seed"), 7);
  // Fz_N of the 10th row (line 11) made NaN, then infinite.
  std::istringstream in(read(d / "run" / "log.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const std::vector<std::string> header = cells_of(lines[0]);
  const auto fz = static_cast<std::size_t>(std::find(header.begin(), header.end(), "Fz_N") - header.begin());
  for (const char* bad : {"nan", "inf"}) {
    std::vector<std::string> cells = cells_of(lines[10]);
    cells[fz] = bad;
    std::string text;
    for (std::size_t i = 0; i < lines.size(); ++i) text += (i == 10 ? joined(cells) : lines[i]) + "\n";
    fs::create_directories(d / "bad");
    write(d / "bad" / "log.csv", text);
    const Result r = imacatch("metrics " + q(d / "bad" / "log.csv"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("log.csv:11: column 'Fz_N': force is"), std::string::npos) << r.out;
    EXPECT_EQ(read(d / "bad" / "log.csv"), text);
  }
}

// 10. What a user sees: the exit-code table in --help, progress of run and compare, readable
// paths of a mostly vertical drop.
TEST(Issue15Cli, Case10HelpProgressAndPaths) {
  const Result help = imacatch("--help");
  EXPECT_EQ(help.code, 0);
  for (const char* s : {"Exit codes", "0    ok", "1    usage", "2    bad input", "3    not success", "4    output error",
                        "130  interrupted"}) {
    EXPECT_NE(help.out.find(s), std::string::npos) << s << "\n" << help.out;
  }
  const fs::path d = scratch("c10");
  const Result run = imacatch("run " + kDrop + kFast + " --out " + q(d / "run"));
  // A 0.4 s trial ends with the ball still settling: not caught, exit 3, every output written.
  EXPECT_EQ(run.code, 3) << run.out;
  EXPECT_NE(run.out.find("trial not caught"), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(d / "run" / "metrics.json"));
  EXPECT_NE(run.out.find("run: drop-1d / VM-VIC: simulating 0.4 s"), std::string::npos) << run.out;
  // A drop with a slight sideways drift (6 cm/s: ~2 cm in y over a 0.3 m fall): paths.png is
  // drawn, and not at equal scale (that would be a sliver 2 cm wide and 35 cm high).
  const Result cmp = imacatch("compare " + kDrop + kFast + " --set 'ball.release_velocity_mps=[0,0.06,0]'" +
                              " --methods HOLD,VM-KL --jobs 1 --out " + q(d / "cmp"));
  EXPECT_NE(cmp.out.find("compare: 2/2 methods done"), std::string::npos) << cmp.out;
  ASSERT_TRUE(fs::exists(d / "cmp" / "paths.gp")) << cmp.out;
  const std::string gp = read(d / "cmp" / "paths.gp");
  EXPECT_EQ(gp.find("set size ratio -1"), std::string::npos) << gp;
  EXPECT_NE(gp.find("y axis stretched"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("top view"), std::string::npos) << gp;  // a drop has no x motion to show
}

// 3-D trials (issue 18): the report plots x beside y and z, and all three force components;
// compare's paths.png adds a top view (x-y) beside the side view (y-z).
TEST(Issue15Cli, Case10bThreeDimensionalReportAndPaths) {
  const fs::path d = scratch("c10b");
  const std::string t3 = (imacatch::test::config_dir() / "throw-3d-lateral.yaml").string();
  const std::string fast = " --set perception.mode=direct --set duration_s=0.8 --set seed=3";
  const Result run = imacatch("run " + t3 + fast + " --out " + q(d / "run"));
  ASSERT_TRUE(fs::exists(d / "run" / "report.gp")) << run.out;
  const std::string report = read(d / "run" / "report.gp");
  for (const char* s : {"x_O (ball)", "dx_O/dt (ball)", "'F_x'", "'F_y'", "y_O (ball)"})
    EXPECT_NE(report.find(s), std::string::npos) << s << "\n" << report;
  EXPECT_TRUE(fs::exists(d / "run" / "report.png"));
  const Result cmp = imacatch("compare " + t3 + fast + " --methods VM-VIC --jobs 1 --out " + q(d / "cmp"));
  ASSERT_TRUE(fs::exists(d / "cmp" / "paths.gp")) << cmp.out;
  const std::string gp = read(d / "cmp" / "paths.gp");
  EXPECT_NE(gp.find("x-y paths (top view"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set multiplot layout 1,2"), std::string::npos) << gp;
  EXPECT_TRUE(fs::exists(d / "cmp" / "paths.png"));
}

}  // namespace
