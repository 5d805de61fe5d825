#include "support_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace imacatch::app {

namespace fs = std::filesystem;

namespace {
// A gnuplot string literal.
std::string gp_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("''") : std::string(1, c);
  return q + "'";
}
}  // namespace

std::map<std::string, int> log_columns(const fs::path& log_csv) {
  std::ifstream in(log_csv);
  std::string header;
  std::map<std::string, int> col;
  if (!std::getline(in, header)) return col;
  std::stringstream ss(header);
  int i = 1;
  for (std::string name; std::getline(ss, name, ',');) col[name] = i++;
  return col;
}

std::string output_name(const std::string& scenario_name) {
  std::string out;
  for (const char c : scenario_name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' ||
                    c == '_';
    out += ok ? c : '_';
  }
  if (out.find_first_not_of('.') == std::string::npos) return "unnamed";
  for (std::size_t i = 0; i < out.size() && out[i] == '.'; ++i) out[i] = '_';  // no hidden folder
  return out;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string run_gnuplot(const fs::path& script_path, const fs::path& png, const std::string& script) {
  try {
    AtomicOutput out(png);
    write_file_atomically(script_path, "set output " + gp_quote(out.temp_path().string()) + "\n" + script);
    const fs::path log = script_path.string() + ".log";
    const std::string cmd = "gnuplot " + shell_quote(script_path.string()) + " 2>" + shell_quote(log.string());
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      return "gnuplot failed (exit " + std::to_string(rc) + "); is gnuplot installed (scripts/setup.sh)? see " +
             log.string();
    }
    out.commit();
    std::error_code ec;
    fs::remove(log, ec);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

nlohmann::json write_trial_outputs(const experiment::TrialResult& result, const experiment::Scenario& scenario,
                                   const fs::path& dir) {
  fs::create_directories(dir);
  std::string csv;
  const nlohmann::json j = experiment::trial_document(result, scenario, experiment::trial_metrics(result, scenario, &csv));
  write_file_atomically(dir / "log.csv", csv);
  write_file_atomically(dir / "metrics.json", j.dump(2) + "\n");
  return j;
}

std::string write_report_png(const fs::path& dir, const nlohmann::json& metrics, const std::string& title) {
  metrics::TrialLog log;
  try {
    log = metrics::read_csv(dir / "log.csv");
  } catch (const std::exception& e) {
    return e.what();
  }
  if (log.rows.empty()) return (dir / "log.csv").string() + ": no rows";
  const std::map<std::string, int> col = log_columns(dir / "log.csv");
  auto c = [&](const std::string& name) {
    std::string ref(1, '$');
    ref.append(std::to_string(col.at(name)));
    return ref;
  };
  auto any_finite = [&](auto get) {
    return std::any_of(log.rows.begin(), log.rows.end(), [&](const metrics::LogRow& r) { return std::isfinite(get(r)); });
  };
  double y_min = INFINITY, y_max = -INFINITY;
  for (const auto& r : log.rows) {
    y_min = std::min(y_min, r.ball_x_m.y());
    y_max = std::max(y_max, r.ball_x_m.y());
  }
  const bool moves_in_y = y_max - y_min > 0.01;
  double x_min = INFINITY, x_max = -INFINITY;
  for (const auto& r : log.rows) {
    x_min = std::min(x_min, r.ball_x_m.x());
    x_max = std::max(x_max, r.ball_x_m.x());
  }
  const bool moves_in_x = x_max - x_min > 0.01;  // a 3-D trial
  const bool have_kp = any_finite([](const metrics::LogRow& r) { return r.Kp_z; });
  const bool have_kd = any_finite([](const metrics::LogRow& r) { return r.Kd_z; });
  const double f_w = log.ball_mass_kg * 9.81;

  std::ostringstream gp;
  gp << "set terminal pngcairo size 1500,1000 font 'sans,10'\n"
     << "set datafile separator ','\n"
     << "set datafile missing ''\n"
     << "set key top right font ',9'\nset grid\n"
     << "set xrange [" << log.rows.front().t_s << ":" << log.rows.back().t_s << "]\n"
     << "set xlabel 't [s]'\n";
  // POC bands (shaded) and the contact instant (red dotted line) on every panel.
  int obj = 1;
  for (std::size_t i = 0; i < log.rows.size();) {
    if (log.rows[i].phase != metrics::Phase::POC) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < log.rows.size() && log.rows[j + 1].phase == metrics::Phase::POC) ++j;
    gp << "set object " << obj++ << " rect from " << log.rows[i].t_s << ", graph 0 to " << log.rows[j].t_s
       << ", graph 1 fc rgb '#dde8ff' fs solid 0.6 noborder behind\n";
    gp << "set label " << obj++ << " 'POC' at " << log.rows[i].t_s << ", graph 0.96 offset 0.5,0 tc rgb '#3355aa'\n";
    i = j + 1;
  }
  gp << "set label " << obj++ << " 'PRC' at graph 0.01, graph 0.96 tc rgb '#555555'\n";
  if (metrics.contains("t_contact_s") && metrics["t_contact_s"].is_number()) {
    const double tc = metrics["t_contact_s"].get<double>();
    gp << "set arrow 1 from " << tc << ", graph 0 to " << tc << ", graph 1 nohead dt 3 lw 2 lc rgb 'red'\n";
  }
  gp << "set multiplot layout 2,3 title " << gp_quote(title) << "\n";
  const std::string L = gp_quote((dir / "log.csv").string());
  auto series = [&](bool first, const std::string& x, const std::string& y, const std::string& style, const std::string& t) {
    return (first ? L : std::string("''")) + " every ::1 using (" + x + "):(" + y + ") " + style + " t " + gp_quote(t);
  };
  const std::string t = c("t_s");
  // 1. positions
  gp << "set title 'position'\nset ylabel '[m]'\nplot " << series(true, t, c("z_m"), "w l lw 2 lc rgb '#1f77b4'", "z")
     << ", " << series(false, t, c("zd_m"), "w l dt 2 lc rgb '#1f77b4'", "z_d") << ", "
     << series(false, t, c("ball_z_m"), "w l lc rgb '#ff7f0e'", "z_O (ball)");
  if (moves_in_y) {
    gp << ", " << series(false, t, c("y_m"), "w l lw 2 lc rgb '#2ca02c'", "y") << ", "
       << series(false, t, c("yd_m"), "w l dt 2 lc rgb '#2ca02c'", "y_d") << ", "
       << series(false, t, c("ball_y_m"), "w l lc rgb '#d62728'", "y_O (ball)");
  }
  if (moves_in_x) {
    gp << ", " << series(false, t, c("x_m"), "w l lw 2 lc rgb '#8c564b'", "x") << ", "
       << series(false, t, c("xd_m"), "w l dt 2 lc rgb '#8c564b'", "x_d") << ", "
       << series(false, t, c("ball_x_m"), "w l lc rgb '#e377c2'", "x_O (ball)");
  }
  gp << "\n";
  // 2. velocities
  gp << "set title 'velocity'\nset ylabel '[m/s]'\nplot " << series(true, t, c("vz_mps"), "w l lw 2 lc rgb '#1f77b4'", "dz/dt")
     << ", " << series(false, t, c("ball_vz_mps"), "w l lc rgb '#ff7f0e'", "dz_O/dt (ball)");
  if (moves_in_y) {
    gp << ", " << series(false, t, c("vy_mps"), "w l lw 2 lc rgb '#2ca02c'", "dy/dt") << ", "
       << series(false, t, c("ball_vy_mps"), "w l lc rgb '#d62728'", "dy_O/dt (ball)");
  }
  if (moves_in_x) {
    gp << ", " << series(false, t, c("vx_mps"), "w l lw 2 lc rgb '#8c564b'", "dx/dt") << ", "
       << series(false, t, c("ball_vx_mps"), "w l lc rgb '#e377c2'", "dx_O/dt (ball)");
  }
  gp << "\n";
  // 3. force
  gp << (moves_in_x ? "set title 'F/T force (tared, world frame)'\nset ylabel 'F [N]'\nplot "
                     : "set title 'F/T force z (tared, world frame)'\nset ylabel 'F_z [N]'\nplot ")
     << series(true, t, c("Fz_N"), "w l lc rgb '#1f77b4'", "F_z");
  if (moves_in_x) {  // a tilted basket takes the impact in x and y too
    gp << ", " << series(false, t, c("Fx_N"), "w l lc rgb '#8c564b'", "F_x") << ", "
       << series(false, t, c("Fy_N"), "w l lc rgb '#2ca02c'", "F_y");
  }
  gp << ", " << f_w << " w l dt 2 lc rgb 'black' t 'W_O'\n";
  // 4. stiffness
  gp << "set title 'stiffness z'\nset ylabel 'K'\n";
  if (have_kp || have_kd) {
    if (have_kd) gp << "set y2tics\n";
    gp << "plot ";
    bool first = true;
    if (have_kp) {
      gp << series(true, t, c("Kp_z"), "w l lw 2 lc rgb '#9467bd'", "K_p z");
      first = false;
    }
    if (have_kd) gp << (first ? "" : ", ") << series(first, t, c("Kd_z"), "w l lc rgb '#8c564b' axes x1y2", "K_d z [N/m] (right)");
    gp << "\n";
    if (have_kd) gp << "unset y2tics\n";
  } else {
    gp << "set yrange [0:1]\nplot NaN t 'K_p z not logged (method without a Cartesian stiffness)'\nset autoscale y\n";
  }
  // 5. torques
  gp << "set title 'joint torques / limits'\nset ylabel 'tau / tau_{lim}'\nset yrange [-1.05:1.05]\nplot ";
  for (int jn = 1; jn <= 7; ++jn) {
    gp << series(jn == 1, t, c("tau" + std::to_string(jn) + "_Nm") + "/" + std::to_string(kTauLimitNm[jn - 1]), "w l",
                 "tau" + std::to_string(jn))
       << (jn < 7 ? ", " : "\n");
  }
  gp << "set autoscale y\n";
  // 6. dynamic impact measure
  if (any_finite([](const metrics::LogRow& r) { return r.w_fd; })) {
    gp << "set title 'dynamic impact measure'\nset ylabel 'w_{fd}'\nplot " << series(true, t, c("w_fd"), "w l lw 2", "w_fd") << "\n";
  } else {
    gp << "set title 'dynamic impact measure'\nset ylabel 'w_{fd}'\nset yrange [0:1]\nplot NaN t 'w_fd not logged'\n";
  }
  gp << "unset multiplot\n";
  return run_gnuplot(dir / "report.gp", dir / "report.png", gp.str());
}

}  // namespace imacatch::app
