// imacatch.run, imacatch.sweep and Trial (src/experiment): one trial of a scenario on the MuJoCo
// testbed, its metrics (the metrics.json document), its 1 kHz log as numpy arrays, and sweeps of
// many trials as a structured array. The GIL is released while trials run.
//
// Trial.log: one read-only numpy array per log.csv column. The per-tick columns are strided views
// of the C++ log rows (no copy; the Trial keeps them alive); the three trial-level columns
// (ball_mass_kg, released, lock_reason) are computed as log.csv computes them. The views hold the
// values in memory; log.csv (Trial.save) rounds them to 9 significant digits, and the metrics are
// computed from the log as written (experiment::trial_metrics), as the CLI does.
#include "bindings.hpp"

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/sweep.hpp"
#include "imacatch/experiment/trial.hpp"
#include "imacatch/experiment/trial_document.hpp"
#include "imacatch/metrics/summary.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

namespace imacatch::python {

namespace {

namespace fs = std::filesystem;
using metrics::LogRow;

// One finished trial: the scenario it ran, the result, log.csv's text and metrics.json's.
struct Trial {
  experiment::Scenario scenario;
  experiment::TrialResult result;
  std::string log_csv;
  std::string metrics_json;
};

// --- overrides: {key: value} as the CLI's --set key=value (YAML values)

std::string yaml_value(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string s = "[";
    for (const py::handle item : v) s += (s.size() > 1 ? ", " : "") + yaml_value(item);
    return s + "]";
  }
  return py::str(v).cast<std::string>();  // numbers (Python's repr is valid YAML)
}

experiment::Overrides overrides_of(const py::dict& overrides, const std::optional<std::string>& method,
                                   const std::optional<std::int64_t>& seed) {
  std::vector<std::string> assignments;
  for (const auto& [key, value] : overrides) assignments.push_back(py::str(key).cast<std::string>() + "=" + yaml_value(value));
  experiment::Overrides ov = experiment::parse_overrides(assignments);  // ConfigError -> ValueError
  if (method) ov.emplace_back("method", *method);
  if (seed) ov.emplace_back("seed", std::to_string(*seed));
  return ov;
}

std::shared_ptr<Trial> run(const std::string& scenario, const std::optional<std::string>& method,
                           const std::optional<std::int64_t>& seed, const py::dict& overrides) {
  const experiment::Overrides ov = overrides_of(overrides, method, seed);
  auto t = std::make_shared<Trial>();
  const py::gil_scoped_release nogil;
  t->scenario = experiment::load_scenario(scenario, ov);
  t->result = experiment::run_trial(t->scenario);
  const metrics::TrialMetrics m = experiment::trial_metrics(t->result, t->scenario, &t->log_csv);
  t->metrics_json = experiment::trial_document(t->result, t->scenario, m).dump(2) + "\n";
  return t;
}

// --- Trial.save: log.csv and metrics.json, each through a temporary renamed into place.

void write_file(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw OutputFileError(path.string() + ": cannot write");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputFileError(path.string() + ": cannot write (" + ec.message() + ")");
  }
}

void save(const Trial& t, const std::string& dir) {
  const py::gil_scoped_release nogil;
  fs::create_directories(dir);  // filesystem_error -> OSError
  write_file(fs::path(dir) / "log.csv", t.log_csv);
  write_file(fs::path(dir) / "metrics.json", t.metrics_json);
}

// --- Trial.log: the log.csv columns as numpy arrays.

// Byte offset of a LogRow member (computed on an instance: LogRow holds Eigen members).
template <class M>
std::size_t offset_of(M LogRow::*member) {
  static const LogRow proto{};
  return static_cast<std::size_t>(reinterpret_cast<const char*>(&(proto.*member)) -
                                  reinterpret_cast<const char*>(&proto));
}

struct Column {
  std::string name;
  std::size_t offset;
  std::string format;  // numpy dtype of the field
};

// The per-row columns of log.csv in its order (metrics::write_csv); the trial-level ones
// (ball_mass_kg, released, lock_reason) are marked with an empty format.
const std::vector<Column>& columns() {
  static const std::vector<Column> cols = [] {
    std::vector<Column> c;
    auto num = [&](const std::string& name, std::size_t off) { c.push_back({name, off, "<f8"}); };
    auto vec3 = [&](const std::string& a, const std::string& b, const std::string& d, std::size_t off) {
      num(a, off);
      num(b, off + sizeof(double));
      num(d, off + 2 * sizeof(double));
    };
    auto joints = [&](const std::string& prefix, const std::string& suffix, std::size_t off) {
      for (std::size_t j = 0; j < 7; ++j) num(prefix + std::to_string(j + 1) + suffix, off + j * sizeof(double));
    };
    auto flag = [&](const std::string& name, std::size_t off) { c.push_back({name, off, "?"}); };
    num("t_s", offset_of(&LogRow::t_s));
    c.push_back({"phase", offset_of(&LogRow::phase), "u1"});
    vec3("x_m", "y_m", "z_m", offset_of(&LogRow::x_m));
    vec3("vx_mps", "vy_mps", "vz_mps", offset_of(&LogRow::v_mps));
    vec3("xd_m", "yd_m", "zd_m", offset_of(&LogRow::xd_m));
    vec3("ball_x_m", "ball_y_m", "ball_z_m", offset_of(&LogRow::ball_x_m));
    vec3("ball_vx_mps", "ball_vy_mps", "ball_vz_mps", offset_of(&LogRow::ball_v_mps));
    vec3("Fx_N", "Fy_N", "Fz_N", offset_of(&LogRow::F_N));
    flag("in_contact", offset_of(&LogRow::in_contact));
    num("Kp_z", offset_of(&LogRow::Kp_z));
    joints("tau", "_Nm", offset_of(&LogRow::tau_Nm));
    num("w_fd", offset_of(&LogRow::w_fd));
    joints("tau_cmd", "_Nm", offset_of(&LogRow::tau_cmd_Nm));
    flag("safety_locked", offset_of(&LogRow::safety_locked));
    joints("q", "_rad", offset_of(&LogRow::q_rad));
    vec3("ball_est_x_m", "ball_est_y_m", "ball_est_z_m", offset_of(&LogRow::ball_est_m));
    vec3("xc_est_x_m", "xc_est_y_m", "xc_est_z_m", offset_of(&LogRow::xc_est_m));
    num("tc_est_s", offset_of(&LogRow::tc_est_s));
    num("Kd_z", offset_of(&LogRow::Kd_z));
    flag("measurement", offset_of(&LogRow::measurement));
    vec3("Fx_raw_N", "Fy_raw_N", "Fz_raw_N", offset_of(&LogRow::F_raw_N));
    for (const char* trial_level : {"ball_mass_kg", "released", "lock_reason"}) c.push_back({trial_level, 0, ""});
    num("m_u_kg", offset_of(&LogRow::m_u_kg));
    c.push_back({"plan_status", offset_of(&LogRow::plan_status), "S24"});
    c.push_back({"controller_status", offset_of(&LogRow::controller_status), "S24"});
    flag("box_limited", offset_of(&LogRow::box_limited));
    flag("torque_saturated", offset_of(&LogRow::torque_saturated));
    vec3("normal_x", "normal_y", "normal_z", offset_of(&LogRow::normal));
    return c;
  }();
  return cols;
}

py::array read_only(py::array a) {
  a.attr("flags").attr("writeable") = false;
  return a;
}

// The trial-level columns as log.csv writes them (metrics::write_csv).
py::array trial_level_column(const std::string& name, const metrics::TrialLog& log) {
  const auto n = static_cast<py::ssize_t>(log.rows.size());
  if (name == "ball_mass_kg") {
    py::array_t<double> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_at(i) = log.ball_mass_kg;
    return a;
  }
  if (name == "released") {
    py::array_t<bool> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_at(i) = log.rows[static_cast<std::size_t>(i)].t_s >= log.t_release_s - 1e-12;
    return a;
  }
  const std::string reason = metrics::csv_text_field(log.lock_reason);  // on the locked rows
  py::list values;
  for (const auto& r : log.rows) values.append(r.safety_locked ? reason : std::string());
  return py::module_::import("numpy").attr("array")(values, "U");
}

py::dict log_arrays(const py::object& self) {
  const Trial& t = self.cast<const Trial&>();
  const metrics::TrialLog& log = t.result.log;
  const auto n = static_cast<py::ssize_t>(log.rows.size());
  const auto* base = reinterpret_cast<const char*>(log.rows.data());
  py::dict d;
  for (const Column& c : columns()) {
    if (c.format.empty()) {
      d[c.name.c_str()] = read_only(trial_level_column(c.name, log));
    } else if (n == 0) {
      d[c.name.c_str()] = read_only(py::array(py::dtype(c.format), std::vector<py::ssize_t>{0}));
    } else {
      d[c.name.c_str()] = read_only(py::array(py::dtype(c.format), {n}, {static_cast<py::ssize_t>(sizeof(LogRow))},
                                              base + c.offset, self));
    }
  }
  return d;
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// --- sweep: trial k with seed S + k, as `imacatch sweep`; the records as a structured array.

py::array records_array(const std::vector<experiment::SweepTrial>& trials) {
  py::list names, formats;
  for (const char* f : {"k", "seed", "success", "safety_lock", "lock_reason", "error", "wall_s"}) names.append(f);
  for (const char* f : {"<i8", "<u8", "?", "?", "O", "O", "<f8"}) formats.append(f);
  for (const auto& metric : metrics::summary_metric_names()) {
    names.append(metric);
    formats.append("<f8");
  }
  py::dict spec;
  spec["names"] = names;
  spec["formats"] = formats;
  py::array out = py::module_::import("numpy").attr("empty")(trials.size(), py::dtype::from_args(spec));
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const metrics::TrialRecord& r = trials[i].record;
    py::list row;
    row.append(r.k);
    row.append(r.seed);
    row.append(r.success);
    row.append(r.safety_lock);
    row.append(r.lock_reason);
    row.append(r.error);
    row.append(trials[i].wall_s);
    for (const auto& metric : metrics::summary_metric_names()) {
      const auto& v = r.values.at(metric);
      row.append(v ? *v : std::numeric_limits<double>::quiet_NaN());
    }
    out[py::int_(i)] = py::tuple(row);
  }
  return out;
}

py::array sweep(const std::string& scenario, std::int64_t trials, std::int64_t seed, const std::optional<std::string>& method,
                const py::dict& overrides, unsigned jobs) {
  if (trials < 0) throw std::invalid_argument("sweep: trials = " + std::to_string(trials) + ", expected >= 0");
  if (seed < 0 || seed + std::max<std::int64_t>(trials - 1, 0) > experiment::kMaxSeed)
    throw std::invalid_argument("sweep: seeds " + std::to_string(seed) + " .. " + std::to_string(seed + trials - 1) +
                                " outside the scenario key seed's range 0 .. 1e+12");
  const experiment::Overrides base = overrides_of(overrides, method, std::nullopt);
  std::vector<experiment::SweepTrial> results(static_cast<std::size_t>(trials));
  {
    const py::gil_scoped_release nogil;
    experiment::sweep_scenario(scenario, base, seed, 0);  // a bad scenario fails here, not as N error rows
    experiment::parallel_for(results.size(), jobs ? jobs : experiment::default_jobs(), [&](std::size_t i) {
      results[i] = experiment::run_sweep_trial(scenario, base, seed, static_cast<std::int64_t>(i));
    });
  }
  return records_array(results);
}

}  // namespace

void bind_trials(py::module_& m) {
  m.attr("PHASES") = py::make_tuple("PRC", "POC");  // Trial.log["phase"] codes
  m.attr("methods") = experiment::known_methods();
  py::class_<Trial, std::shared_ptr<Trial>>(m, "Trial", "One finished trial (imacatch.run)")
      .def_property_readonly("metrics", [](const Trial& t) { return json_loads(t.metrics_json); },
                             "metrics.json as a dict (the CLI's keys: the paper's metrics, scenario, method, seed, "
                             "safety_margins, timing)")
      .def_property_readonly("log", &log_arrays,
                             "log.csv's columns as read-only numpy arrays (phase: 0 PRC, 1 POC, see PHASES; "
                             "plan_status / controller_status: bytes)")
      .def("save", &save, py::arg("dir"), "writes dir/log.csv and dir/metrics.json (as imacatch run)")
      .def_property_readonly("log_csv", [](const Trial& t) { return t.log_csv; }, "log.csv's text")
      .def_property_readonly("scenario", [](const Trial& t) { return t.scenario.name; })
      .def_property_readonly("method", [](const Trial& t) { return t.scenario.method; })
      .def_property_readonly("seed", [](const Trial& t) { return t.scenario.seed; })
      .def_property_readonly("duration_s", [](const Trial& t) { return t.scenario.duration_s; })
      .def_property_readonly("sim_error", [](const Trial& t) { return t.result.sim_error; },
                             "non-empty when the physics failed (the trial is then not a success)")
      .def_property_readonly("wall_s", [](const Trial& t) { return t.result.wall_s; });
  m.def("run", &run, py::arg("scenario"), py::arg("method") = py::none(), py::arg("seed") = py::none(),
        py::arg("overrides") = py::dict(),
        "Runs one trial of a scenario file (as `imacatch run`); overrides: {key: value} as --set key=value. "
        "Returns the Trial whether or not the ball was caught (see metrics['success']).");
  m.def("sweep", &sweep, py::arg("scenario"), py::arg("trials"), py::arg("seed") = 0, py::arg("method") = py::none(),
        py::arg("overrides") = py::dict(), py::arg("jobs") = 0u,
        "Runs trials k = 0 .. trials-1 with seed + k (as `imacatch sweep`) on jobs threads (0: all cores); returns "
        "a structured array of trials.csv's columns (null metrics as NaN) plus wall_s");
}

}  // namespace imacatch::python
