// imacatch sweep SCENARIO.yaml [--method M] --trials N --seed S [--shard i/n] [--jobs J] --out DIR
//                [--set key=value]... [--progress]
// imacatch sweep ... --out DIR --slurm --shards n [--partition P] [--array-parallel K] [--time T]
//                [--dry-run]
// imacatch merge DIR... --out DIR
// imacatch merge --slurm DIR
//
// Trial k (0 <= k < N) runs the scenario with seed S + k, so its result depends on (scenario,
// overrides, method, S, k) only, never on jobs or shards; shard i/n runs the trials with
// k % n == i. Outputs: DIR/trials.csv (one row per trial, by k), DIR/summary.json (trials,
// success_rate, safety_locks, per-metric median/p95; no wall times: byte-identical for the same
// inputs), DIR/timing.json (wall times) and DIR/sweep.json (what was run, for merge):
//   {"scenario": name, "method": M, "seed": S, "trials": N, "set": ["key=value", ...],
//    "shard": [i, n]}   (merge requires equal scenario, method, seed, trials and set; its output
//                        has shard [0, 1])
// Checked before any trial runs: N <= kMaxSweepTrials, 0 <= S and S + N - 1 <= the largest seed.
// A trial that throws becomes an error row ("exception: ...") of trials.csv; the outputs are
// written and the command exits 3 (kExitNotSuccess). merge exits 3 on error rows as well.
//
// --slurm runs the sweep as a Slurm job array (layout in support_slurm.hpp): task i runs shard
// i/n into DIR/shards/<i>; a merge job (--dependency=afterok:<array>) writes DIR/summary.json and
// trials.csv, byte-identical to a local sweep's; a second merge job (afternotok:<array>) runs when
// a task failed and names each failed shard with its log (exit 3); --kill-on-invalid-dep cancels
// whichever of the two can no longer run. Shards whose output is complete are not submitted
// again, so re-running the same command resumes a sweep. --dry-run prints the scripts and the
// sbatch commands and writes nothing.
#include "command_registry.hpp"
#include "support_flags.hpp"
#include "support_outputs.hpp"
#include "support_parallel.hpp"
#include "support_slurm.hpp"

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/sweep.hpp"
#include "imacatch/experiment/trial.hpp"
#include "imacatch/metrics/summary.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace imacatch;
using nlohmann::json;

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json summary_json(const json& manifest, const metrics::Summary& s) {
  json j;
  j["scenario"] = manifest.at("scenario");
  j["method"] = manifest.at("method");
  j["seed"] = manifest.at("seed");
  j["set"] = manifest.at("set");
  j["trials"] = s.trials;
  j["success_rate"] = s.success_rate;
  j["successes"] = s.successes;
  j["safety_locks"] = s.safety_locks;
  j["lock_reasons"] = json::object();
  for (const auto& [reason, n] : s.lock_reasons) j["lock_reasons"][reason] = n;
  j["sim_errors"] = s.sim_errors;
  j["metrics"] = json::object();
  for (const auto& [name, st] : s.metrics) j["metrics"][name] = {{"n", st.n}, {"median", opt(st.median)}, {"p95", opt(st.p95)}, {"max", opt(st.max)}};
  return j;
}

// Writes trials.csv and summary.json of the records (sorted by k).
void write_results(const fs::path& dir, std::vector<metrics::TrialRecord> records, const json& manifest) {
  std::sort(records.begin(), records.end(), [](const auto& a, const auto& b) { return a.k < b.k; });
  std::ostringstream csv;
  metrics::write_trials_csv(records, csv);
  app::write_file_atomically(dir / "trials.csv", csv.str());
  app::write_file_atomically(dir / "sweep.json", manifest.dump(2) + "\n");
  app::write_file_atomically(dir / "summary.json", summary_json(manifest, metrics::summarize(records)).dump(2) + "\n");
}

// Upper bound of --trials: summary.json's medians keep every trial's record in memory and one
// trial is 0.1 to 1 s of CPU, so 10^6 trials are already days of computing; a larger study is
// several sweeps with distinct --seed.
constexpr std::int64_t kMaxSweepTrials = 1'000'000;

// A trial that threw (bad scenario for that seed, solver exception) is an error row of
// trials.csv; the outputs are written, and the command exits kExitNotSuccess naming the first.
void throw_if_error_rows(const std::vector<metrics::TrialRecord>& records) {
  std::size_t errors = 0;
  const metrics::TrialRecord* first = nullptr;
  for (const auto& r : records) {
    if (r.error.rfind("exception: ", 0) != 0) continue;
    ++errors;
    if (!first) first = &r;
  }
  if (errors == 0) return;
  throw app::CommandError(std::to_string(errors) + " of " + std::to_string(records.size()) +
                              " trials are error rows in trials.csv (first: k = " + std::to_string(first->k) + ", " +
                              first->error + ")",
                          app::kExitNotSuccess);
}

// The keys every output of one sweep shares (merge requires them equal).
constexpr const char* kSweepKeys[] = {"scenario", "method", "seed", "trials", "set"};

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw app::CommandError(p.string() + ": cannot open (not a sweep output folder?)", 2);
  try {
    return json::parse(in);
  } catch (const std::exception& e) {
    throw app::CommandError(p.string() + ": " + e.what(), 2);
  }
}

// A sweep output folder: its sweep.json and the rows of its trials.csv.
struct SweepOutput {
  json manifest;
  std::vector<metrics::TrialRecord> records;
};

SweepOutput read_sweep_output(const fs::path& dir) {
  SweepOutput s;
  s.manifest = read_json(dir / "sweep.json");
  const fs::path tp = dir / "trials.csv";
  std::ifstream in(tp);
  if (!in) throw app::CommandError(tp.string() + ": cannot open", 2);
  try {
    s.records = metrics::read_trials_csv(in, tp.string());
  } catch (const std::exception& e) {
    throw app::CommandError(e.what(), 2);
  }
  return s;
}

// The number of trials k < trials with k % sn == si.
std::size_t shard_trial_count(std::int64_t trials, unsigned si, unsigned sn) {
  return trials > si ? static_cast<std::size_t>((trials - 1 - si) / sn + 1) : std::size_t{0};
}

struct SweepOptions {
  std::string scenario, method, shard = "0/1", out;
  std::int64_t trials = 0;
  std::int64_t seed = 0;
  unsigned jobs = 0;
  std::vector<std::string> set;
  bool progress = false;
  // --slurm
  bool slurm = false, dry_run = false;
  unsigned shards = 0, array_parallel = 0;
  std::string partition, time;
};

void parse_shard(const std::string& text, unsigned& si, unsigned& sn) {
  char slash = 0;
  std::istringstream ss(text);
  if (!(ss >> si >> slash >> sn) || slash != '/' || sn == 0 || si >= sn || !ss.eof()) {
    throw app::CommandError("--shard: expected i/n with 0 <= i < n, got '" + text + "'", 2);
  }
}

// The --set overrides and --method, checked; and the seed range S .. S + N - 1.
experiment::Overrides base_overrides(const SweepOptions& o) {
  experiment::Overrides base;
  base = experiment::parse_overrides(o.set);
  if (!o.method.empty()) base.emplace_back("method", o.method);
  if (o.seed + (o.trials - 1) > experiment::kMaxSeed) {
    throw app::CommandError("--seed " + std::to_string(o.seed) + " --trials " + std::to_string(o.trials) +
                                ": the last trial's seed S + N - 1 = " + std::to_string(o.seed + o.trials - 1) +
                                " is beyond the largest seed 1e+12 (the scenario key seed's range)",
                            app::kExitUsage);
  }
  return base;
}

experiment::Scenario scenario_of(const SweepOptions& o, const experiment::Overrides& base, std::int64_t k) {
  return experiment::sweep_scenario(o.scenario, base, o.seed, k);
}

// sweep.json of shard si/sn, from the scenario of trial first_k (checked to load and to name a
// method that runs).
json sweep_manifest(const SweepOptions& o, const experiment::Overrides& base, std::int64_t first_k, unsigned si,
                    unsigned sn) {
  const experiment::Scenario first = scenario_of(o, base, first_k);
  const auto& runnable = experiment::runnable_methods();
  if (std::find(runnable.begin(), runnable.end(), first.method) == runnable.end()) {
    throw app::CommandError("method '" + first.method + "' cannot run yet", 2);
  }
  return {{"scenario", first.name}, {"method", first.method}, {"seed", o.seed}, {"trials", o.trials},
          {"set", o.set}, {"shard", {si, sn}}};
}

// Runs shard si/sn of the sweep here and writes its outputs.
void run_local(const SweepOptions& o, const experiment::Overrides& base, unsigned si, unsigned sn) {
  // The trials of this shard, k = si + i sn for i in [0, count): computed, never listed.
  const std::size_t count = shard_trial_count(o.trials, si, sn);
  auto k_of = [&](std::size_t i) { return static_cast<std::int64_t>(si + i * sn); };
  const json manifest = sweep_manifest(o, base, count ? k_of(0) : 0, si, sn);
  const fs::path dir(o.out);
  fs::create_directories(dir);

  const unsigned jobs = o.jobs ? o.jobs : app::default_jobs();
  std::vector<metrics::TrialRecord> records(count);
  std::vector<double> wall(count, 0.0), tick_median(count, 0.0), tick_max(count, 0.0);
  const bool tty = app::stderr_is_tty();
  const bool show = tty || o.progress;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0 - std::chrono::seconds(10);
  app::parallel_for(
      count, jobs,
      [&](std::size_t i) {
        experiment::SweepTrial t = experiment::run_sweep_trial(o.scenario, base, o.seed, k_of(i));
        records[i] = std::move(t.record);
        wall[i] = t.wall_s;
        tick_median[i] = t.tick_median_us;
        tick_max[i] = t.tick_max_us;
      },
      [&](std::size_t done, std::size_t n) {
        if (!show) return;
        const auto now = std::chrono::steady_clock::now();
        if (done < n && now - last_print < std::chrono::milliseconds(500)) return;
        last_print = now;
        const double el = std::chrono::duration<double>(now - t0).count();
        const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
        const double left = rate > 0 ? static_cast<double>(n - done) / rate : 0.0;
        std::fprintf(stderr, "%ssweep: %zu/%zu trials, %.2f trials/s, %.0f s left%s", tty ? "\r" : "", done, n, rate, left,
                     tty ? (done == n ? "\n" : "") : "\n");
        std::fflush(stderr);
      });
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_results(dir, records, manifest);
  json timing = {{"wall_s", total_s}, {"jobs", jobs}, {"trials_run", count},
                 {"trials_per_s", total_s > 0 ? static_cast<double>(count) / total_s : 0.0}};
  if (!wall.empty()) {
    std::vector<double> w = wall, tm = tick_median;
    std::sort(w.begin(), w.end());
    std::sort(tm.begin(), tm.end());
    timing["trial_wall_s"] = {{"median", w[w.size() / 2]}, {"max", w.back()}};
    timing["controller_tick_us"] = {{"median_of_medians", tm[tm.size() / 2]},
                                    {"max", *std::max_element(tick_max.begin(), tick_max.end())}};
  }
  app::write_file_atomically(dir / "timing.json", timing.dump(2) + "\n");
  std::cout << metrics::summarize(records).trials << " trials -> " << (dir / "summary.json").string() << "\n";
  throw_if_error_rows(records);
}

// ---------------------------------------------------------------------------------------------
// --slurm

// "" when layout.shard_dir(i) holds the complete output of shard i of the plan
// ({"scenario", "method", "seed", "trials", "set", "shards": n}), else what is wrong with it.
std::string shard_problem(const app::SlurmLayout& layout, unsigned i, const json& plan) {
  const fs::path dir = layout.shard_dir(i);
  const auto n = plan.at("shards").get<unsigned>();
  SweepOutput s;
  try {
    s = read_sweep_output(dir);
  } catch (const app::CommandError& e) {
    return e.what();
  }
  for (const char* key : kSweepKeys) {
    if (s.manifest.value(key, json()) != plan.value(key, json())) {
      return (dir / "sweep.json").string() + " has " + key + " " + s.manifest.value(key, json()).dump() +
             ", the sweep has " + plan.value(key, json()).dump();
    }
  }
  if (s.manifest.value("shard", json()) != json{i, n}) {
    return (dir / "sweep.json").string() + " is shard " + s.manifest.value("shard", json()).dump() + ", not [" +
           std::to_string(i) + "," + std::to_string(n) + "]";
  }
  if (!fs::exists(dir / "summary.json")) return (dir / "summary.json").string() + ": missing (the shard did not finish)";
  const std::size_t expected = shard_trial_count(plan.at("trials").get<std::int64_t>(), i, n);
  std::set<std::int64_t> ks;
  for (const auto& r : s.records) {
    if (r.k % n == i) ks.insert(r.k);
  }
  if (ks.size() != expected || s.records.size() != expected) {
    return (dir / "trials.csv").string() + " has " + std::to_string(s.records.size()) + " rows, " +
           std::to_string(ks.size()) + " of the shard's " + std::to_string(expected) + " trials";
  }
  return "";
}

// The shard's sweep command (shell words) up to --shard and --out: this binary, the scenario's
// absolute path and every option that changes the trials.
std::string shard_command(const SweepOptions& o, unsigned jobs) {
  std::string cmd = app::shell_quote(app::this_executable()) + " sweep " +
                    app::shell_quote(fs::absolute(o.scenario).lexically_normal().string());
  if (!o.method.empty()) cmd += " --method " + app::shell_quote(o.method);
  cmd += " --trials " + std::to_string(o.trials) + " --seed " + std::to_string(o.seed);
  for (const auto& s : o.set) cmd += " --set " + app::shell_quote(s);
  cmd += " --jobs " + std::to_string(jobs);
  if (o.progress) cmd += " --progress";
  return cmd;
}

// The keys of jobs.json.
constexpr const char* kSlurmJobKeys[] = {"shards", "merge", "merge_after_failure"};

// A second submission to the same folder while the first one's jobs are queued would run the
// same shards twice and race on their outputs.
void refuse_queued_submission(const app::SlurmLayout& layout) {
  if (!fs::exists(layout.jobs())) return;
  const json jobs = read_json(layout.jobs());
  std::vector<std::string> ids;
  for (const char* key : kSlurmJobKeys) {
    if (jobs.value(key, json()).is_string()) ids.push_back(jobs.at(key).get<std::string>());
  }
  const std::string queued = app::queued_jobs(ids);
  if (!queued.empty()) {
    throw app::CommandError("jobs " + queued + " of the last submission to " + layout.out.string() +
                                " are still queued or running (" + layout.jobs().string() +
                                "); wait for them or scancel them",
                            app::kExitUsage);
  }
}

// Writes the plan and the scripts, and submits the shards that are not complete and the merge.
void submit_slurm(const SweepOptions& o, const experiment::Overrides& base) {
  if (o.shards > o.trials) {
    throw app::CommandError("--shards " + std::to_string(o.shards) + " > --trials " + std::to_string(o.trials) +
                                ": a shard would have no trial",
                            app::kExitUsage);
  }
  json plan = sweep_manifest(o, base, 0, 0, 1);
  plan.erase("shard");
  plan["shards"] = o.shards;
  const app::SlurmLayout layout{fs::absolute(o.out).lexically_normal()};
  app::check_sbatch_path("--out", layout.out);
  std::vector<unsigned> todo;
  for (unsigned i = 0; i < o.shards; ++i) {
    if (!shard_problem(layout, i, plan).empty()) todo.push_back(i);
  }
  const unsigned jobs = o.jobs ? o.jobs : 1;  // one CPU per task unless --jobs asks for more
  const app::SlurmJobOptions job{"imacatch-" + app::output_name(plan.at("scenario").get<std::string>()), o.partition,
                                 o.time, o.array_parallel, jobs};
  const std::string shards_sh = app::shards_script(layout, job, todo, o.shards, shard_command(o, jobs));
  const std::string merge_sh = app::merge_script(layout, job, app::this_executable());
  // The merge's sbatch flags: run after the array (kind afterok or afternotok), or be cancelled
  // once that can no longer happen.
  auto after = [](const std::string& kind, const std::string& array) {
    return std::vector<std::string>{"--dependency=" + kind + ":" + array, "--kill-on-invalid-dep=yes"};
  };
  const std::string complete = std::to_string(o.shards - todo.size()) + " of " + std::to_string(o.shards) +
                               " shards complete" + (todo.empty() ? "" : ", submitting " + app::array_spec(todo, 0));
  if (o.dry_run) {
    std::cout << "# " << complete << "\n";
    if (!todo.empty()) std::cout << "# " << layout.shards_script().string() << "\n" << shards_sh;
    std::cout << "# " << layout.merge_script().string() << "\n" << merge_sh << "# submission\n";
    if (!todo.empty()) {
      std::cout << app::sbatch_command({}, layout.shards_script()) << "\n"
                << app::sbatch_command(after("afterok", "<shards job>"), layout.merge_script()) << "\n"
                << app::sbatch_command(after("afternotok", "<shards job>"), layout.merge_script()) << "\n";
    } else {
      std::cout << app::sbatch_command({}, layout.merge_script()) << "\n";
    }
    return;
  }
  refuse_queued_submission(layout);
  fs::create_directories(layout.log_dir());  // Slurm does not create the folders of --output
  app::write_file_atomically(layout.plan(), plan.dump(2) + "\n");
  app::write_file_atomically(layout.merge_script(), merge_sh);
  json ids = json::object();
  for (const char* key : kSlurmJobKeys) ids[key] = nullptr;
  if (todo.empty()) {
    ids["merge"] = app::sbatch_submit({}, layout.merge_script());
  } else {
    app::write_file_atomically(layout.shards_script(), shards_sh);
    const std::string array = app::sbatch_submit({}, layout.shards_script());
    ids["shards"] = array;
    ids["merge"] = app::sbatch_submit(after("afterok", array), layout.merge_script());
    ids["merge_after_failure"] = app::sbatch_submit(after("afternotok", array), layout.merge_script());
  }
  app::write_file_atomically(layout.jobs(), ids.dump(2) + "\n");
  std::cout << "slurm: " << complete << "; jobs " << ids.dump() << "; merge log " << layout.merge_log().string()
            << "\n";
}

void setup_sweep(CLI::App& sub) {
  auto o = std::make_shared<SweepOptions>();
  sub.add_option("scenario", o->scenario, "scenario file (configs/*.yaml)")->required();
  sub.add_option("--method", o->method, "method (default: the scenario's)");
  sub.add_option("--trials", o->trials, "number of trials N (trial k uses seed S + k)")
      ->required()
      ->check(app::integer_in(1, kMaxSweepTrials,
                              "records are kept in memory for the medians and 10^6 trials are days of CPU; "
                              "split a larger study into sweeps with distinct --seed"));
  sub.add_option("--seed", o->seed, "base seed S")->required()->check(app::seed_value());
  auto* shard = sub.add_option("--shard", o->shard, "i/n: run only the trials with k % n == i (default 0/1)");
  sub.add_option("--jobs", o->jobs, "parallel trials (default: all cores; with --slurm 1 per task)")
      ->check(app::integer_in(1, 1024));
  sub.add_option("--out", o->out, "output folder")->required();
  sub.add_option("--set", o->set, "override a scenario field, e.g. --set ball.restitution=0.5")->take_all();
  sub.add_flag("--progress", o->progress, "progress on stderr even when it is not a terminal");
  auto* slurm = sub.add_flag("--slurm", o->slurm, "submit as a Slurm job array of --shards tasks and a merge job")
                    ->excludes(shard);
  auto* shards = sub.add_option("--shards", o->shards, "with --slurm: number of shards n (array tasks)")
                     ->check(app::integer_in(1, kMaxSweepTrials))
                     ->needs(slurm);
  slurm->needs(shards);
  sub.add_option("--partition", o->partition, "with --slurm: the partition of every job")
      ->check(app::sbatch_word())
      ->needs(slurm);
  sub.add_option("--array-parallel", o->array_parallel, "with --slurm: at most K shards run at once (--array=...%K)")
      ->check(app::integer_in(1, kMaxSweepTrials))
      ->needs(slurm);
  sub.add_option("--time", o->time, "with --slurm: time limit of each job (sbatch --time, e.g. 30 or 1:00:00)")
      ->check(app::sbatch_word())
      ->needs(slurm);
  sub.add_flag("--dry-run", o->dry_run, "with --slurm: print the scripts and sbatch commands, submit nothing")
      ->needs(slurm);
  sub.callback([o] {
    unsigned si = 0, sn = 1;
    parse_shard(o->shard, si, sn);
    const experiment::Overrides base = base_overrides(*o);
    if (o->slurm) {
      submit_slurm(*o, base);
    } else {
      run_local(*o, base, si, sn);
    }
  });
}

// ---------------------------------------------------------------------------------------------
// Combines sweep outputs (equal kSweepKeys, every trial k < N exactly once) into dir; exits 3
// after writing when trials are error rows, as the sweep itself does.
void merge_outputs(const std::vector<std::string>& dirs, const fs::path& dir) {
  json manifest;
  std::vector<metrics::TrialRecord> all;
  std::map<std::int64_t, std::string> owner;
  for (const auto& d : dirs) {
    SweepOutput s = read_sweep_output(d);
    if (manifest.is_null()) {
      manifest = s.manifest;
    } else {
      for (const char* key : kSweepKeys) {
        if (s.manifest.value(key, json()) != manifest.value(key, json())) {
          throw app::CommandError(std::string("merge: ") + d + " has " + key + " " + s.manifest.value(key, json()).dump() +
                                      ", " + dirs.front() + " has " + manifest.value(key, json()).dump(),
                                  2);
        }
      }
    }
    for (auto& r : s.records) {
      const auto [it, fresh] = owner.emplace(r.k, d);
      if (!fresh) {
        throw app::CommandError("merge: trial " + std::to_string(r.k) + " is in both " + it->second + " and " + d, 2);
      }
      all.push_back(std::move(r));
    }
  }
  const auto n = manifest.at("trials").get<std::int64_t>();
  std::vector<std::int64_t> missing;
  for (std::int64_t k = 0; k < n; ++k) {
    if (!owner.count(k)) missing.push_back(k);
  }
  for (const auto& [k, d] : owner) {
    if (k < 0 || k >= n) throw app::CommandError("merge: " + d + " has trial " + std::to_string(k) + " of a " + std::to_string(n) + "-trial sweep", 2);
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + std::to_string(missing[i]);
    if (missing.size() > 10) list += ", ...";
    throw app::CommandError("merge: " + std::to_string(missing.size()) + " of " + std::to_string(n) +
                                " trials missing (k = " + list + ")",
                            2);
  }
  manifest["shard"] = {0, 1};
  fs::create_directories(dir);
  write_results(dir, all, manifest);
  std::cout << all.size() << " trials -> " << (dir / "summary.json").string() << "\n";
  throw_if_error_rows(all);
}

// merge --slurm DIR: the shards of DIR/slurm/plan.json into DIR. A shard that is missing or
// incomplete (its task failed, was cancelled or never ran) is named with its log, nothing is
// written, and the merge exits 3.
void merge_slurm(const fs::path& out) {
  const app::SlurmLayout layout{out};
  const json plan = read_json(layout.plan());
  const auto n = plan.at("shards").get<unsigned>();
  std::vector<std::string> dirs, failed;
  for (unsigned i = 0; i < n; ++i) {
    dirs.push_back(layout.shard_dir(i).string());
    const std::string problem = shard_problem(layout, i, plan);
    if (problem.empty()) continue;
    const fs::path log = layout.shard_log(i);
    failed.push_back("  shard " + std::to_string(i) + ": " + problem + "\n    log: " + log.string() +
                     (fs::exists(log) ? "" : " (absent: the task never started)"));
  }
  if (!failed.empty()) {
    std::string msg = "merge: " + std::to_string(failed.size()) + " of " + std::to_string(n) +
                      " shards failed or are incomplete; nothing written (re-running the sweep command "
                      "resubmits only these):";
    for (const auto& f : failed) msg += "\n" + f;
    throw app::CommandError(msg, app::kExitNotSuccess);
  }
  merge_outputs(dirs, out);
}

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out, slurm;
};

void setup_merge(CLI::App& sub) {
  auto o = std::make_shared<MergeOptions>();
  auto* dirs = sub.add_option("dirs", o->dirs, "sweep output folders (shards) to combine");
  auto* out = sub.add_option("--out", o->out, "output folder");
  sub.add_option("--slurm", o->slurm, "the --out DIR of a `sweep --slurm`: combine DIR/shards/* into DIR")
      ->excludes(dirs)
      ->excludes(out);
  sub.callback([o] {
    if (!o->slurm.empty()) return merge_slurm(fs::absolute(o->slurm).lexically_normal());
    if (o->dirs.empty() || o->out.empty()) {
      throw app::CommandError("merge: expected DIR... --out DIR, or --slurm DIR", app::kExitUsage);
    }
    merge_outputs(o->dirs, o->out);
  });
}

const imacatch::app::CommandRegistrar reg_sweep{
    "sweep", "run N seeded trials of a scenario (sharded, parallel, or on Slurm); writes trials.csv, summary.json",
    &setup_sweep};
const imacatch::app::CommandRegistrar reg_merge{"merge", "combine sweep shards into one trials.csv and summary.json",
                                                &setup_merge};

}  // namespace
