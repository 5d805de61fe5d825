// issue 20 without a cluster: `sweep --slurm --dry-run` (the scripts, nothing written), the flag
// checks, a missing sbatch, and `merge --slurm` over shards run here (equal to the local sweep;
// a missing shard named with its log, exit 3). The real Slurm run is tests/slurm/test_slurm_sweep.sh.
#include "../apps/cli_util.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using imacatch::test::clean_dir;
using imacatch::test::cli;
using imacatch::test::read_text;
using nlohmann::json;

const std::string kDrop = (imacatch::test::config_dir() / "drop-1d.yaml").string();
const std::string kSweep =
    "sweep " + kDrop + " --set method=HOLD --set perception.mode=direct --set duration_s=0.4 --trials 8 --seed 3";

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(SlurmCli, DryRunPrintsBothScriptsAndWritesNothing) {
  const fs::path d = clean_dir("slurm_dry") / "out";
  const auto r = cli(kSweep + " --out " + d.string() + " --slurm --shards 5 --array-parallel 2 --partition gpu,cpu" +
                         " --time 1:00:00 --jobs 3 --dry-run",
                     false);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "# 0 of 5 shards complete, submitting 0-4\n")) << r.out;
  EXPECT_TRUE(has(r.out, "#SBATCH --array=0-4%2\n")) << r.out;
  EXPECT_TRUE(has(r.out, "#SBATCH --partition=gpu,cpu\n")) << r.out;
  EXPECT_TRUE(has(r.out, "#SBATCH --time=1:00:00\n")) << r.out;
  EXPECT_TRUE(has(r.out, "#SBATCH --cpus-per-task=3\n")) << r.out;
  EXPECT_TRUE(has(r.out, "#SBATCH --output=" + (d / "slurm" / "logs" / "shard-%a.log").string() + "\n")) << r.out;
  EXPECT_TRUE(has(r.out, " --set 'method=HOLD' --set 'perception.mode=direct' --set 'duration_s=0.4' --jobs 3 --shard \"${SLURM_ARRAY_TASK_ID}/5\"")) << r.out;
  EXPECT_TRUE(has(r.out, " merge --slurm '" + d.string() + "'\n")) << r.out;
  EXPECT_TRUE(has(r.out, "'--dependency=afterok:<shards job>' '--kill-on-invalid-dep=yes'")) << r.out;
  EXPECT_TRUE(has(r.out, "'--dependency=afternotok:<shards job>' '--kill-on-invalid-dep=yes'")) << r.out;
  EXPECT_FALSE(fs::exists(d));
}

TEST(SlurmCli, FlagsAreCheckedBeforeAnythingIsSubmitted) {
  const fs::path d = clean_dir("slurm_flags");
  const std::string out = " --out " + (d / "o").string();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {kSweep + out + " --shards 2", "--shards requires --slurm"},
      {kSweep + out + " --slurm", "--slurm requires --shards"},
      {kSweep + out + " --slurm --shards 2 --shard 0/2", "excludes"},
      {kSweep + out + " --slurm --shards 9 --dry-run", "--shards 9 > --trials 8: a shard would have no trial"},
      {kSweep + out + " --slurm --shards 2 --partition 'a;b' --dry-run", "--partition: 'a;b'"},
      {kSweep + out + " --slurm --shards 2 --time '' --dry-run", "--time: ''"},
      {kSweep + " --out '" + (d / "a b").string() + "' --slurm --shards 2 --dry-run", "has a space, quote or '%'"},
  };
  for (const auto& c : cases) {
    const auto r = cli(c.args);
    EXPECT_EQ(r.code, 1) << c.args << "\n" << r.out;
    EXPECT_TRUE(has(r.out, c.message)) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(d / "o"));
}

TEST(SlurmCli, MissingSbatchIsNotSuccess) {
  const fs::path d = clean_dir("slurm_nosbatch");
  // The sweep under `env` with a PATH that has no sbatch.
  const std::string cmd = "env PATH=/nonexistent " + std::string(IMACATCH_CLI) + " " + kSweep + " --out " +
                          (d / "o").string() + " --slurm --shards 2 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  EXPECT_EQ(WEXITSTATUS(status), 3) << out;
  EXPECT_TRUE(has(out, "sbatch failed (exit 127")) << out;
  EXPECT_FALSE(fs::exists(d / "o" / "slurm" / "jobs.json"));
}

// merge --slurm over shards run here with the commands of the scripts, and plan.json as
// `sweep --slurm` writes it.
TEST(SlurmCli, MergeOfTheShardsEqualsTheLocalSweepAndNamesAMissingShard) {
  const fs::path d = clean_dir("slurm_merge");
  ASSERT_EQ(cli(kSweep + " --jobs 2 --out " + (d / "local").string()).code, 0);
  const fs::path out = d / "cluster";
  for (int i = 0; i < 4; ++i) {
    const auto r = cli(kSweep + " --jobs 1 --shard " + std::to_string(i) + "/4 --out " +
                       (out / "shards" / std::to_string(i)).string());
    ASSERT_EQ(r.code, 0) << r.out;
  }
  json plan = json::parse(read_text(d / "local" / "sweep.json"));
  plan.erase("shard");
  plan["shards"] = 4;
  fs::create_directories(out / "slurm");
  std::ofstream(out / "slurm" / "plan.json") << plan.dump(2);

  fs::rename(out / "shards" / "2", d / "shard2");
  const auto failed = cli("merge --slurm " + out.string());
  EXPECT_EQ(failed.code, 3) << failed.out;
  EXPECT_TRUE(has(failed.out, "merge: 1 of 4 shards failed or are incomplete")) << failed.out;
  EXPECT_TRUE(has(failed.out, "shard 2: " + (out / "shards" / "2" / "sweep.json").string() + ": cannot open"))
      << failed.out;
  EXPECT_TRUE(has(failed.out, "log: " + (out / "slurm" / "logs" / "shard-2.log").string() +
                                  " (absent: the task never started)"))
      << failed.out;
  EXPECT_FALSE(fs::exists(out / "summary.json"));

  fs::rename(d / "shard2", out / "shards" / "2");
  const auto merged = cli("merge --slurm " + out.string());
  ASSERT_EQ(merged.code, 0) << merged.out;
  for (const char* f : {"summary.json", "trials.csv", "sweep.json"}) {
    EXPECT_EQ(read_text(out / f), read_text(d / "local" / f)) << f;
  }
}

}  // namespace
