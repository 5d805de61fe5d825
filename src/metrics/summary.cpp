#include "imacatch/error.hpp"
#include "imacatch/metrics/summary.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <istream>
#include <iterator>
#include <ostream>
#include <sstream>

namespace imacatch::metrics {

const std::vector<std::string>& summary_metric_names() {
  static const std::vector<std::string> names = {"LOI_Ns",     "DRI",         "BTI_ms",         "F_max_N",
                                                 "VME_mps",    "x_err_m",     "ADIM",           "tau_max_Nm",
                                                 "tau_rms_sum_Nm", "t_contact_s", "t_c_est_s",
                                                 "estimate_error_norm_m", "normal_angle_deg",
                                                 "reflex_ratio_max", "safety_ratio_max"};
  return names;
}

// Columns a trials.csv written before they existed may lack (read as null).
bool optional_column(const std::string& name) { return name == "reflex_ratio_max" || name == "safety_ratio_max"; }

std::optional<double> metric_value(const TrialMetrics& m, const std::string& name) {
  if (name == "LOI_Ns") return m.LOI_Ns;
  if (name == "DRI") return m.DRI;
  if (name == "BTI_ms") return m.BTI_ms;
  if (name == "F_max_N") return m.F_max_N;
  if (name == "VME_mps") return m.VME_mps;
  if (name == "x_err_m") return m.x_err_m;
  if (name == "ADIM") return m.ADIM;
  if (name == "tau_max_Nm") return m.tau_max_Nm;
  if (name == "tau_rms_sum_Nm") return m.tau_rms_sum_Nm;
  if (name == "t_contact_s") return m.t_contact_s;
  if (name == "t_c_est_s") return m.t_c_est_s;
  if (name == "estimate_error_norm_m") return m.estimate_error_norm_m;
  if (name == "normal_angle_deg") return m.normal_angle_deg;
  return std::nullopt;
}

TrialRecord TrialRecord::from(std::int64_t k, std::uint64_t seed, const TrialMetrics& m, const std::string& error) {
  TrialRecord r;
  r.k = k;
  r.seed = seed;
  r.success = m.success && error.empty();
  r.safety_lock = m.safety_lock;
  r.lock_reason = m.safety_lock ? m.lock_reason : std::string();
  r.error = error;
  for (const auto& n : summary_metric_names()) r.values[n] = metric_value(m, n);
  return r;
}

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}
}  // namespace

void write_trials_csv(const std::vector<TrialRecord>& records, std::ostream& out) {
  out << "k,seed,success,safety_lock,lock_reason,error";
  for (const auto& n : summary_metric_names()) out << ',' << n;
  out << '\n';
  char buf[40];
  for (const auto& r : records) {
    out << r.k << ',' << r.seed << ',' << (r.success ? 1 : 0) << ',' << (r.safety_lock ? 1 : 0) << ','
        << csv_text_field(r.lock_reason) << ',' << csv_text_field(r.error);
    for (const auto& n : summary_metric_names()) {
      out << ',';
      const auto it = r.values.find(n);
      if (it != r.values.end() && it->second && std::isfinite(*it->second)) {
        std::snprintf(buf, sizeof buf, "%.17g", *it->second);
        out << buf;
      }
    }
    out << '\n';
  }
}

std::vector<TrialRecord> read_trials_csv(std::istream& in, const std::string& source) {
  std::string line;
  if (!std::getline(in, line)) throw FileError(source, "empty file (no header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split(line);
  auto find = [&](const std::string& name) -> std::size_t {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw FileError(source, "missing required column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ck = find("k"), cs = find("seed"), cok = find("success"), clk = find("safety_lock"),
                    crs = find("lock_reason"), cer = find("error");
  std::vector<std::pair<std::string, std::size_t>> cm;
  for (const auto& n : summary_metric_names()) {
    if (optional_column(n) && std::find(header.begin(), header.end(), n) == header.end()) continue;
    cm.emplace_back(n, find(n));
  }

  std::vector<TrialRecord> out;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line);
    if (f.size() != header.size()) {
      throw FileError(ErrorSite::at_line(source, line_no), std::to_string(f.size()) + " fields, the header has " +
                     std::to_string(header.size()));
    }
    auto bad = [&](std::size_t c) {
      return FileError(ErrorSite::at_line(source, line_no, "column '" + header[c] + "'"), "malformed value '" + f[c] + "'");
    };
    auto integer = [&](std::size_t c, auto& v) {
      const auto res = std::from_chars(f[c].data(), f[c].data() + f[c].size(), v);
      if (f[c].empty() || res.ec != std::errc() || res.ptr != f[c].data() + f[c].size()) throw bad(c);
    };
    auto flag = [&](std::size_t c) {
      if (f[c] == "1") return true;
      if (f[c] == "0") return false;
      throw bad(c);
    };
    TrialRecord r;
    integer(ck, r.k);
    integer(cs, r.seed);
    r.success = flag(cok);
    r.safety_lock = flag(clk);
    r.lock_reason = f[crs];
    r.error = f[cer];
    for (const auto& [name, c] : cm) {
      if (f[c].empty()) {
        r.values[name] = std::nullopt;
        continue;
      }
      double v = 0.0;
      const auto res = std::from_chars(f[c].data(), f[c].data() + f[c].size(), v);
      if (res.ec != std::errc() || res.ptr != f[c].data() + f[c].size()) throw bad(c);
      r.values[name] = v;
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::optional<double> quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return frac == 0.0 ? v[lo] : v[lo] + frac * (v[hi] - v[lo]);
}

Summary summarize(const std::vector<TrialRecord>& records) {
  Summary s;
  s.trials = records.size();
  for (const auto& r : records) {
    if (r.success) ++s.successes;
    if (r.safety_lock) {
      ++s.safety_locks;
      ++s.lock_reasons[r.lock_reason];
    }
    if (!r.error.empty()) ++s.sim_errors;
  }
  s.success_rate = s.trials ? static_cast<double>(s.successes) / static_cast<double>(s.trials) : 0.0;
  for (const auto& n : summary_metric_names()) {
    std::vector<double> v;
    for (const auto& r : records) {
      const auto it = r.values.find(n);
      if (it != r.values.end() && it->second && std::isfinite(*it->second)) v.push_back(*it->second);
    }
    MetricStat st;
    st.n = v.size();
    st.median = quantile(v, 0.5);
    st.p95 = quantile(v, 0.95);
    if (!v.empty()) st.max = *std::max_element(v.begin(), v.end());
    s.metrics.emplace_back(n, st);
  }
  return s;
}

}  // namespace imacatch::metrics
