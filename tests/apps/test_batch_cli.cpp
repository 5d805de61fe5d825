// imacatch metrics / compare / sweep / merge end to end, on short HOLD trials of the 1-D drop.
#include "cli_util.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>

namespace fs = std::filesystem;
using imacatch::test::clean_dir;
using imacatch::test::cli;
using imacatch::test::read_text;
using nlohmann::json;

namespace {
const std::string kDrop = (imacatch::test::config_dir() / "drop-1d.yaml").string();
const std::string kShort = " --set method=HOLD --set duration_s=0.6";
}  // namespace

TEST(MetricsCli, RecomputesMetricsJsonFromTheLog) {
  const fs::path d = clean_dir("metrics_cli");
  ASSERT_EQ(cli("run " + kDrop + kShort + " --out " + d.string()).code, 0);
  const json run = json::parse(read_text(d / "metrics.json"));
  const auto r = cli("metrics " + (d / "log.csv").string(), false);
  ASSERT_EQ(r.code, 0) << r.out;
  const json re = json::parse(r.out);
  for (const char* key : {"success", "safety_lock", "lock_reason", "LOI_Ns", "DRI", "BTI_ms", "F_max_N", "VME_mps",
                          "x_err_m", "ADIM", "tau_max_Nm", "tau_rms_sum_Nm", "t_contact_s", "t_c_est_s"}) {
    ASSERT_TRUE(re.contains(key)) << key;
  }
  for (const auto& [key, value] : re.items()) {
    ASSERT_TRUE(run.contains(key)) << key;
    EXPECT_EQ(value, run[key]) << key;  // bit for bit: metrics.json is computed from log.csv as written
  }
  EXPECT_TRUE(re["t_contact_s"].is_number());
  // Timing is kept apart from the deterministic keys.
  ASSERT_TRUE(run.contains("timing"));
  EXPECT_TRUE(run["timing"]["controller_tick_us"].contains("p99"));
  EXPECT_TRUE(run["timing"].contains("wall_s"));
  EXPECT_FALSE(run.contains("wall_s"));
  // A shorter window changes the windowed metrics only.
  const json shorter = json::parse(cli("metrics " + (d / "log.csv").string() + " --t-poc 0.05", false).out);
  EXPECT_EQ(shorter["t_contact_s"], re["t_contact_s"]);
  EXPECT_EQ(shorter["VME_mps"], re["VME_mps"]);
}

TEST(MetricsCli, BadLogIsNamed) {
  const fs::path d = clean_dir("metrics_cli_bad");
  std::ofstream(d / "log.csv") << "t_s,phase,x_m\n0,PRC,0\n";
  const auto r = cli("metrics " + (d / "log.csv").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("missing required column 'y_m'"), std::string::npos) << r.out;
  const auto m = cli("metrics " + (d / "nope.csv").string());
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.out.find("nope.csv: cannot open"), std::string::npos) << m.out;
}

TEST(CompareCli, WritesTablesWithMethodsAsRows) {
  const fs::path d = clean_dir("compare_cli");
  const auto r = cli("compare " + kDrop + " --methods HOLD --set duration_s=0.6 --jobs 2 --out " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(d / "HOLD" / "metrics.json"));
  EXPECT_TRUE(fs::exists(d / "HOLD" / "log.csv"));
  const std::string md = read_text(d / "table.md");
  EXPECT_EQ(md.substr(0, md.find('\n')),
            "| method | LOI [Ns] | DRI [-] | BTI [ms] | F_max [N] | VME [m/s] | x̃ [m] | safety lock | caught |");
  EXPECT_NE(md.find("\n| HOLD | "), std::string::npos) << md;
  EXPECT_EQ(md.find("ADIM"), std::string::npos);  // no -DIM method: no second table
  const std::string csv = read_text(d / "table.csv");
  std::istringstream in(csv);
  std::string header, row, extra;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "method,LOI_Ns,DRI,BTI_ms,F_max_N,VME_mps,x_err_m,safety_lock,lock_reason,success,error");
  EXPECT_EQ(row.substr(0, 5), "HOLD,");
  EXPECT_FALSE(std::getline(in, extra) && !extra.empty());
  // F_max in the table is the method's metrics.json value.
  const json m = json::parse(read_text(d / "HOLD" / "metrics.json"));
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", m["F_max_N"].get<double>());
  EXPECT_NE(row.find(std::string(",") + buf + ","), std::string::npos) << row;
  const std::string png = read_text(d / "forces.png");
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(d / "dim_polar.png"));
  EXPECT_FALSE(fs::exists(d / "paths.png"));  // the ball does not move in y
}

TEST(CompareCli, UnknownOrRepeatedMethodIsAnError) {
  const fs::path d = clean_dir("compare_cli_bad");
  const auto r = cli("compare " + kDrop + " --methods HOLD,XX --out " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("XX"), std::string::npos) << r.out;
  const auto t = cli("compare " + kDrop + " --methods HOLD,HOLD --out " + d.string());
  EXPECT_EQ(t.code, 2) << t.out;
  EXPECT_NE(t.out.find("'HOLD' given twice"), std::string::npos) << t.out;
}

TEST(SweepCli, SameSeedSameSummaryAndShardsMergeToTheSweep) {
  const fs::path d = clean_dir("sweep_cli");
  const std::string base = "sweep " + kDrop + kShort + " --trials 4 --seed 7";
  ASSERT_EQ(cli(base + " --jobs 2 --out " + (d / "a").string()).code, 0);
  ASSERT_EQ(cli(base + " --jobs 1 --out " + (d / "b").string()).code, 0);
  const std::string summary = read_text(d / "a" / "summary.json");
  EXPECT_EQ(summary, read_text(d / "b" / "summary.json"));
  EXPECT_EQ(read_text(d / "a" / "trials.csv"), read_text(d / "b" / "trials.csv"));
  const json s = json::parse(summary);
  EXPECT_EQ(s["trials"], 4);
  for (const char* key : {"success_rate", "safety_locks", "metrics"}) EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_TRUE(s["metrics"]["F_max_N"].contains("median"));
  EXPECT_TRUE(s["metrics"]["F_max_N"].contains("p95"));
  EXPECT_EQ(summary.find("wall"), std::string::npos);
  EXPECT_TRUE(json::parse(read_text(d / "a" / "timing.json")).contains("wall_s"));
  // trials.csv: one row per trial, seed = S + k.
  std::istringstream in(read_text(d / "a" / "trials.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(0, 39), "k,seed,success,safety_lock,lock_reason,");
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line.substr(0, line.find(',', line.find(',') + 1)), std::to_string(k) + "," + std::to_string(7 + k));
  }

  ASSERT_EQ(cli(base + " --shard 0/2 --out " + (d / "s0").string()).code, 0);
  ASSERT_EQ(cli(base + " --shard 1/2 --out " + (d / "s1").string()).code, 0);
  EXPECT_EQ(json::parse(read_text(d / "s0" / "summary.json"))["trials"], 2);
  const auto m = cli("merge " + (d / "s1").string() + " " + (d / "s0").string() + " --out " + (d / "m").string());
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_EQ(read_text(d / "m" / "summary.json"), summary);
  EXPECT_EQ(read_text(d / "m" / "trials.csv"), read_text(d / "a" / "trials.csv"));

  // Merge errors: overlap, missing trials, a shard of another sweep.
  const auto overlap = cli("merge " + (d / "s0").string() + " " + (d / "s0").string() + " --out " + (d / "x").string());
  EXPECT_EQ(overlap.code, 2);
  EXPECT_NE(overlap.out.find("trial 0 is in both"), std::string::npos) << overlap.out;
  const auto missing = cli("merge " + (d / "s0").string() + " --out " + (d / "x").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("2 of 4 trials missing (k = 1, 3)"), std::string::npos) << missing.out;
  fs::copy(d / "s1", d / "other");
  json manifest = json::parse(read_text(d / "other" / "sweep.json"));
  manifest["method"] = "VM-VIC";
  std::ofstream(d / "other" / "sweep.json") << manifest.dump(2);
  const auto other = cli("merge " + (d / "s0").string() + " " + (d / "other").string() + " --out " + (d / "x").string());
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.out.find("has method \"VM-VIC\""), std::string::npos) << other.out;
}

TEST(SweepCli, BadShardIsNamed) {
  const auto r = cli("sweep " + kDrop + kShort + " --trials 2 --seed 1 --shard 2/2 --out " + clean_dir("sweep_bad").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--shard: expected i/n"), std::string::npos) << r.out;
}
