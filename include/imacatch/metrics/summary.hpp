#pragma once
// Many trials of one scenario (imacatch sweep / merge): one record per trial, trials.csv, and the
// summary (success rate, safety locks, per-metric median and p95). sweep and merge both compute
// the summary here, from the same records, so a merged set of shards equals the unsharded sweep.
#include "imacatch/metrics/metrics.hpp"

#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace imacatch::metrics {

// The metrics summarised, in trials.csv's column order.
const std::vector<std::string>& summary_metric_names();
// The value of one of summary_metric_names() (empty = null).
std::optional<double> metric_value(const TrialMetrics& m, const std::string& name);

struct TrialRecord {
  std::int64_t k = 0;       // trial index in the sweep
  std::uint64_t seed = 0;   // the scenario seed it ran with (sweep seed + k)
  bool success = false;
  bool safety_lock = false;
  std::string lock_reason;  // empty unless safety_lock
  std::string error;        // a physics failure (sim_error), empty otherwise
  std::map<std::string, std::optional<double>> values;  // summary_metric_names() -> value

  static TrialRecord from(std::int64_t k, std::uint64_t seed, const TrialMetrics& m, const std::string& error);
};

// trials.csv: `k,seed,success,safety_lock,lock_reason,error,<metrics...>`, one row per record in
// the given order; numbers as %.17g (exact round trip), null as an empty field; commas, quotes and
// line breaks in the text fields are replaced by ';', '\'' and ' '.
void write_trials_csv(const std::vector<TrialRecord>& records, std::ostream& out);
// Reads trials.csv; throws FileError (source, line, column) on a malformed file.
std::vector<TrialRecord> read_trials_csv(std::istream& in, const std::string& source);

struct MetricStat {
  std::size_t n = 0;  // trials where the metric is not null
  std::optional<double> median, p95, max;
};

struct Summary {
  std::size_t trials = 0;
  double success_rate = 0.0;
  std::size_t successes = 0;
  std::size_t safety_locks = 0;
  std::size_t sim_errors = 0;
  std::map<std::string, std::size_t> lock_reasons;  // reason -> count
  std::vector<std::pair<std::string, MetricStat>> metrics;  // in summary_metric_names() order
};

// Null-aware: each metric's statistics are over the trials where it is not null (n of them);
// median and p95 are empty when n = 0. Independent of the records' order.
Summary summarize(const std::vector<TrialRecord>& records);

// Quantile q in [0, 1] of the values, linear interpolation between order statistics
// (x[(n−1)q], the common "type 7" definition); empty for no values.
std::optional<double> quantile(std::vector<double> values, double q);

}  // namespace imacatch::metrics
