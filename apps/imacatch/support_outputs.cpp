#include "support_outputs.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace imacatch::app {

namespace fs = std::filesystem;

namespace {
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

// Writes through a temporary file and a rename, so a failure never leaves a half-written output
// and never destroys an earlier complete one.
void write_file_atomically(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

nlohmann::json metrics_to_json(const metrics::TrialMetrics& m) {
  nlohmann::json j;
  j["success"] = m.success;
  j["safety_lock"] = m.safety_lock;
  j["lock_reason"] = m.safety_lock ? nlohmann::json(m.lock_reason) : nlohmann::json(nullptr);
  j["LOI_Ns"] = opt(m.LOI_Ns);
  j["DRI"] = opt(m.DRI);
  j["BTI_ms"] = opt(m.BTI_ms);
  j["F_max_N"] = opt(m.F_max_N);
  j["VME_mps"] = opt(m.VME_mps);
  j["x_err_m"] = opt(m.x_err_m);
  j["ADIM"] = opt(m.ADIM);
  j["tau_max_Nm"] = opt(m.tau_max_Nm);
  j["tau_rms_sum_Nm"] = opt(m.tau_rms_sum_Nm);
  j["t_contact_s"] = opt(m.t_contact_s);
  j["t_c_est_s"] = opt(m.t_c_est_s);
  return j;
}

nlohmann::json write_trial_outputs(const catcher::TrialResult& result, const catcher::Scenario& scenario,
                                   const fs::path& dir) {
  fs::create_directories(dir);
  metrics::MetricParams params;
  params.t_poc_s = scenario.poc.t_poc_s;
  params.force_threshold_N = scenario.poc.force_threshold_N;
  nlohmann::json j = metrics_to_json(metrics::compute_metrics(result.log, params));
  if (!result.sim_error.empty()) {
    j["success"] = false;
    j["sim_error"] = result.sim_error;
  }
  j["scenario"] = scenario.name;
  j["method"] = scenario.method;
  j["seed"] = scenario.seed;
  j["controller_tick_us"] = {{"median", result.controller_tick.median_us},
                             {"p99", result.controller_tick.p99_us},
                             {"max", result.controller_tick.max_us}};
  j["simulated_s"] = result.simulated_s;
  j["wall_s"] = result.wall_s;

  std::ostringstream csv;
  metrics::write_csv(result.log, csv);
  write_file_atomically(dir / "log.csv", csv.str());
  write_file_atomically(dir / "metrics.json", j.dump(2) + "\n");
  return j;
}

std::string write_report_png(const fs::path& dir, const nlohmann::json& metrics, const std::string& title) {
  // Column numbers from the log's header, so the plot follows the schema.
  std::ifstream in(dir / "log.csv");
  std::string header;
  if (!in || !std::getline(in, header)) return (dir / "log.csv").string() + ": cannot read";
  std::map<std::string, int> col;
  {
    std::stringstream ss(header);
    int i = 1;
    for (std::string name; std::getline(ss, name, ',');) col[name] = i++;
  }
  auto c = [&](const std::string& name) { return std::to_string(col.at(name)); };
  const double tau_lim[7] = {87, 87, 87, 87, 12, 12, 12};

  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400,1000 font 'sans,10'\n"
     << "set output " << shell_quote((dir / "report.png").string()) << "\n"
     << "set datafile separator ','\n"
     << "set datafile missing ''\n"
     << "set key top right\nset grid\n"
     << "set multiplot layout 2,2 title " << shell_quote(title) << "\n";
  std::string contact_line;
  if (metrics.contains("t_contact_s") && metrics["t_contact_s"].is_number()) {
    std::ostringstream a;
    a << "set arrow 1 from " << metrics["t_contact_s"].get<double>() << ", graph 0 to "
      << metrics["t_contact_s"].get<double>() << ", graph 1 nohead dt 2 lc rgb 'red'\n";
    contact_line = a.str();
  }
  const std::string log = shell_quote((dir / "log.csv").string());
  gp << contact_line << "set title 'position z'\nset xlabel 't [s]'\nset ylabel 'z [m]'\n"
     << "plot " << log << " every ::1 using " << c("t_s") << ":" << c("z_m") << " w l lw 2 t 'z (basket)', '' every ::1 using "
     << c("t_s") << ":" << c("zd_m") << " w l dt 3 t 'z_d', '' every ::1 using " << c("t_s") << ":" << c("ball_z_m")
     << " w l t 'z_O (ball)'\n";
  gp << contact_line << "set title 'velocity z'\nset ylabel 'vz [m/s]'\n"
     << "plot " << log << " every ::1 using " << c("t_s") << ":" << c("vz_mps") << " w l lw 2 t 'vz (basket)', '' every ::1 using "
     << c("t_s") << ":" << c("ball_vz_mps") << " w l t 'vz_O (ball)'\n";
  gp << contact_line << "set title 'F/T force z (tared, world)'\nset ylabel 'F_z [N]'\n"
     << "plot " << log << " every ::1 using " << c("t_s") << ":" << c("Fz_N") << " w l t 'F_z'\n";
  gp << contact_line << "set title 'joint torques / limits'\nset ylabel 'tau / tau_{lim}'\nset yrange [-1.05:1.05]\n"
     << "plot ";
  for (int j = 1; j <= 7; ++j) {
    gp << (j == 1 ? log : std::string("''")) << " every ::1 using " << c("t_s") << ":($" << c("tau" + std::to_string(j) + "_Nm")
       << "/" << tau_lim[j - 1] << ") w l t 'tau" << j << "'" << (j < 7 ? ", " : "\n");
  }
  gp << "unset multiplot\n";

  const fs::path script = dir / "report.gp";
  try {
    write_file_atomically(script, gp.str());
  } catch (const std::exception& e) {
    return e.what();
  }
  const std::string cmd = "gnuplot " + shell_quote(script.string()) + " 2>" + shell_quote((dir / "report.gp.log").string());
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    return "gnuplot failed (exit " + std::to_string(rc) + "); is gnuplot installed (scripts/setup.sh)? see " +
           (dir / "report.gp.log").string();
  }
  std::error_code ec;
  fs::remove(dir / "report.gp.log", ec);
  return "";
}

}  // namespace imacatch::app
