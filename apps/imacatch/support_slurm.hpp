#pragma once
// `imacatch sweep ... --slurm`: the folder layout of a sweep run as a Slurm job array, the two
// batch scripts, and their submission with sbatch.
//
// Layout under the sweep's output folder DIR (absolute, on a file system every node sees):
//   DIR/shards/<i>/            shard i's sweep output (`sweep --shard i/n --out DIR/shards/<i>`)
//   DIR/slurm/plan.json        {"scenario", "method", "seed", "trials", "set", "shards": n}
//   DIR/slurm/shards.sbatch    the job array: task i runs shard i/n
//   DIR/slurm/merge.sbatch     `imacatch merge --slurm DIR`: DIR/summary.json, trials.csv, sweep.json
//   DIR/slurm/jobs.json        the job ids of the last submission
//   DIR/slurm/logs/shard-<i>.log, merge.log
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace imacatch::app {

struct SlurmLayout {
  std::filesystem::path out;  // DIR

  std::filesystem::path shard_dir(unsigned i) const { return out / "shards" / std::to_string(i); }
  std::filesystem::path slurm_dir() const { return out / "slurm"; }
  std::filesystem::path plan() const { return slurm_dir() / "plan.json"; }
  std::filesystem::path jobs() const { return slurm_dir() / "jobs.json"; }
  std::filesystem::path shards_script() const { return slurm_dir() / "shards.sbatch"; }
  std::filesystem::path merge_script() const { return slurm_dir() / "merge.sbatch"; }
  std::filesystem::path log_dir() const { return slurm_dir() / "logs"; }
  std::filesystem::path shard_log(unsigned i) const { return log_dir() / ("shard-" + std::to_string(i) + ".log"); }
  std::filesystem::path merge_log() const { return log_dir() / "merge.log"; }
};

// The #SBATCH settings both scripts share; empty strings and 0 mean "the cluster's default".
struct SlurmJobOptions {
  std::string job_name;        // shards: job_name, merge: job_name + "-merge"
  std::string partition;       // --partition
  std::string time;            // --time (per task)
  unsigned array_parallel = 0; // the %K of --array: at most K shards at once
  unsigned cpus_per_task = 1;  // --cpus-per-task (= the shard's --jobs)
};

// Refuses a flag value that could break the #SBATCH line it goes into (empty, white space,
// quotes, shell characters, '%'); sbatch checks the rest.
CLI::Validator sbatch_word();
// Throws CommandError (kExitUsage) when a path cannot be written into an #SBATCH line.
void check_sbatch_path(const std::string& flag, const std::filesystem::path& path);

// The --array value of the shard indices (ascending): runs of consecutive indices as ranges,
// "0-3", "1,4-6", with "%K" appended when parallel > 0.
std::string array_spec(const std::vector<unsigned>& indices, unsigned parallel);

// The job array's script. shard_command is the sweep command line (shell words) without --shard
// and --out; the script appends --shard ${SLURM_ARRAY_TASK_ID}/n and --out DIR/shards/<task>.
std::string shards_script(const SlurmLayout& layout, const SlurmJobOptions& options,
                          const std::vector<unsigned>& indices, unsigned n, const std::string& shard_command);

// The merge job's script: `imacatch merge --slurm DIR`.
std::string merge_script(const SlurmLayout& layout, const SlurmJobOptions& options, const std::string& imacatch);

// Runs `sbatch --parsable <args> <script>` and returns the job id. Throws CommandError
// (kExitNotSuccess) with sbatch's output when it cannot be run or fails.
std::string sbatch_submit(const std::vector<std::string>& args, const std::filesystem::path& script);

// The jobs among ids (job or array ids) that are pending or running, as squeue lists them
// ("12_[3-7] 12_1 13"); "" when none is, or squeue does not know them any more.
std::string queued_jobs(const std::vector<std::string>& ids);

// The sbatch command line sbatch_submit runs (for --dry-run and messages).
std::string sbatch_command(const std::vector<std::string>& args, const std::filesystem::path& script);

// The absolute path of the running imacatch binary (/proc/self/exe).
std::string this_executable();

}  // namespace imacatch::app
