#include "support_slurm.hpp"

#include "command_registry.hpp"
#include "support_outputs.hpp"

#include <array>
#include <cstdio>
#include <sstream>
#include <sys/wait.h>

namespace imacatch::app {

namespace fs = std::filesystem;

CLI::Validator sbatch_word() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        const std::string unsafe = " \t\r\n'\"`$\\;&|<>(){}*?!#%";
        if (value.empty() || value.find_first_of(unsafe) != std::string::npos) {
          return "'" + value + "' is empty or has a space, quote or shell character";
        }
        return "";
      },
      "WORD");
}

void check_sbatch_path(const std::string& flag, const std::filesystem::path& path) {
  // #SBATCH lines are split at white space, and Slurm expands %j, %a, ... in --output.
  const std::string unsafe = " \t\r\n'\"\\%";
  if (path.string().find_first_of(unsafe) != std::string::npos) {
    throw CommandError(flag + ": '" + path.string() + "' has a space, quote or '%' (not allowed in #SBATCH --output)",
                       kExitUsage);
  }
}

std::string array_spec(const std::vector<unsigned>& indices, unsigned parallel) {
  std::string spec;
  for (std::size_t a = 0; a < indices.size();) {
    std::size_t b = a;
    while (b + 1 < indices.size() && indices[b + 1] == indices[b] + 1) ++b;
    if (!spec.empty()) spec += ',';
    spec += std::to_string(indices[a]);
    if (b > a) spec += '-' + std::to_string(indices[b]);
    a = b + 1;
  }
  if (parallel > 0) spec += '%' + std::to_string(parallel);
  return spec;
}

namespace {

// The #SBATCH lines both scripts have.
std::string common_header(const SlurmJobOptions& o, const std::string& job_name, const fs::path& log) {
  std::string h = "#!/bin/bash\n";
  h += "#SBATCH --job-name=" + job_name + "\n";
  h += "#SBATCH --output=" + log.string() + "\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  return h;
}

}  // namespace

std::string shards_script(const SlurmLayout& layout, const SlurmJobOptions& options,
                          const std::vector<unsigned>& indices, unsigned n, const std::string& shard_command) {
  // Slurm replaces %a in --output by the array task id.
  std::string s = common_header(options, options.job_name, layout.log_dir() / "shard-%a.log");
  s += "#SBATCH --array=" + array_spec(indices, options.array_parallel) + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(options.cpus_per_task) + "\n";
  s += "# Task i runs the trials k with k % " + std::to_string(n) + " == i of the sweep.\n";
  s += "set -eu\n";
  s += "exec " + shard_command + " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(n) + "\" --out " +
       shell_quote((layout.out / "shards").string()) + "/\"${SLURM_ARRAY_TASK_ID}\"\n";
  return s;
}

std::string merge_script(const SlurmLayout& layout, const SlurmJobOptions& options, const std::string& imacatch) {
  std::string s = common_header(options, options.job_name + "-merge", layout.merge_log());
  s += "#SBATCH --ntasks=1\n";
  s += "# Combines the shards into summary.json and trials.csv; names every failed shard and its log.\n";
  s += "set -eu\n";
  s += "exec " + shell_quote(imacatch) + " merge --slurm " + shell_quote(layout.out.string()) + "\n";
  return s;
}

std::string sbatch_command(const std::vector<std::string>& args, const fs::path& script) {
  std::string cmd = "sbatch --parsable";
  for (const auto& a : args) cmd += " " + shell_quote(a);
  return cmd + " " + shell_quote(script.string());
}

namespace {

struct CommandOutput {
  int code = -1;    // exit code, -1 when the command could not run or was killed
  std::string out;  // stdout and stderr
};

CommandOutput run_capture(const std::string& cmd) {
  CommandOutput r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  return r;
}

}  // namespace

std::string sbatch_submit(const std::vector<std::string>& args, const fs::path& script) {
  const std::string cmd = sbatch_command(args, script);
  const CommandOutput r = run_capture(cmd);
  // --parsable prints "jobid" or "jobid;cluster" as the last line.
  std::string last;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) last = line;
  }
  const std::string id = last.substr(0, last.find(';'));
  const bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
  if (r.code != 0 || !numeric) {
    throw CommandError("sbatch failed (exit " + std::to_string(r.code) + ", is Slurm installed and SLURM_CONF set?): " +
                           cmd + "\n" + r.out,
                       kExitNotSuccess);
  }
  return id;
}

std::string queued_jobs(const std::vector<std::string>& ids) {
  if (ids.empty()) return "";
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  // squeue fails on ids it no longer knows: then none of them is queued.
  const CommandOutput r = run_capture("squeue -h -o %i -j " + shell_quote(list));
  if (r.code != 0) return "";
  std::string queued;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) queued += (queued.empty() ? "" : " ") + line;
  }
  return queued;
}

std::string this_executable() { return fs::canonical("/proc/self/exe").string(); }

}  // namespace imacatch::app
