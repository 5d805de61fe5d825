// The imacatch command line, end to end: exit codes, error messages, and the files `run` writes.
#include "cli_util.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {
using CliResult = imacatch::test::CliRun;
CliResult run_cli(const std::string& args) { return imacatch::test::cli(args); }
fs::path fresh_dir(const std::string& name) { return imacatch::test::clean_dir("cli_" + name); }
std::string slurp(const fs::path& p) { return imacatch::test::read_text(p); }
}  // namespace

TEST(Cli, HelpListsTheContractCommands) {
  const CliResult r = run_cli("--help");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("run"), std::string::npos) << r.out;
  const CliResult rr = run_cli("run --help");
  EXPECT_EQ(rr.code, 0);
  for (const char* opt : {"--method", "--out", "--seed", "--set"}) EXPECT_NE(rr.out.find(opt), std::string::npos) << opt;
}

TEST(Cli, BadScenarioFieldIsNamedAndNothingIsWritten) {
  const fs::path d = fresh_dir("bad");
  {
    std::ofstream(d / "bad.yaml") << "scenario: bad\nball:\n  mass_kg: lots\n";
  }
  const CliResult r = run_cli("run " + (d / "bad.yaml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("ball.mass_kg: expected a number, got 'lots'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "out" / "metrics.json"));
}

TEST(Cli, BadSetOverrideIsNamed) {
  const CliResult r = run_cli("run " + (imacatch::test::config_dir() / "drop-1d.yaml").string() +
                        " --set ball.restitution=2 --out " + fresh_dir("badset").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("ball.restitution: 2 is out of range"), std::string::npos) << r.out;
}

TEST(Cli, UnknownMethodIsAClearError) {
  const CliResult r = run_cli("run " + (imacatch::test::config_dir() / "drop-1d.yaml").string() +
                        " --method VM-XY --out " + fresh_dir("vm").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("method: 'VM-XY'"), std::string::npos) << r.out;
}

TEST(Cli, RunWritesMetricsLogAndReport) {
  const fs::path d = fresh_dir("run");
  const CliResult r = run_cli("run " + (imacatch::test::config_dir() / "drop-1d.yaml").string() +
                        " --set duration_s=0.8 --method HOLD --out " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "metrics.json"));
  for (const char* key : {"success", "safety_lock", "lock_reason", "LOI_Ns", "DRI", "BTI_ms", "F_max_N", "VME_mps",
                          "x_err_m", "ADIM", "tau_max_Nm", "tau_rms_sum_Nm", "t_contact_s", "t_c_est_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // log.csv: header + one row per 1 ms tick.
  std::ifstream log(d / "log.csv");
  std::string line, first_row;
  int rows = -1;
  while (std::getline(log, line)) {
    if (rows == 0) first_row = line;
    ++rows;
  }
  EXPECT_EQ(rows, 800);

  // The ball (centre at 0.67 m, radius 0.031 m) is released at 0.1 s over the held basket, whose
  // catching point (top surface) starts at z_m of the first row: contact by closed-form free fall.
  std::stringstream ss(first_row);
  std::string field;
  for (int i = 0; i < 5; ++i) std::getline(ss, field, ',');  // t_s, phase, x_m, y_m, z_m
  const double z_top = std::stod(field);
  EXPECT_NEAR(z_top, 0.47, 0.005);
  const double t_free_fall = 0.1 + std::sqrt(2.0 * (0.67 - 0.031 - z_top) / 9.81);
  ASSERT_TRUE(j["t_contact_s"].is_number());
  EXPECT_NEAR(j["t_contact_s"].get<double>(), t_free_fall, 0.0015);
  // Pre-impact relative velocity: the basket is still, the ball falls at sqrt(2 g h).
  EXPECT_NEAR(j["VME_mps"].get<double>(), 9.81 * (t_free_fall - 0.1), 0.02);
  EXPECT_GT(j["F_max_N"].get<double>(), 3.0);

  const std::string png = slurp(d / "report.png");
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}
