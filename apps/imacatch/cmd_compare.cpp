// imacatch compare SCENARIO.yaml --methods A,B,... --out DIR [--set key=value]... [--jobs N]
// Runs the scenario once per method (in parallel, one trial per thread) and writes
//   DIR/<method>/{metrics.json,log.csv}
//   DIR/table.md, DIR/table.csv    rows = methods, the columns of tab:1d-metrics-results
//                                  (LOI, DRI, BTI, F_max, VME, x̃) plus safety lock and success;
//                                  with -DIM methods a second table as tab:1dDIM-metrics-results
//                                  (ADIM, τ_max, Σ τ_RMS) in table.md and DIR/table_dim.csv
//   DIR/forces.png                 F_z of every method around its impact (fig:1d_forces_impact)
//   DIR/dim_polar.png              with -DIM methods: per-joint τ_max and τ_RMS against the torque
//                                  limits (fig:1d_dim_polar_plots)
//   DIR/paths.png                  when the ball moves in y: y–z paths of ball and basket
//                                  (fig:2d_time_plots_v2)
//   DIR/timing.json                wall time per method and in all
#include "command_registry.hpp"
#include "support_flags.hpp"
#include "support_outputs.hpp"
#include "support_parallel.hpp"

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <iostream>
#include <memory>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace imacatch;
using nlohmann::json;

struct CompareOptions {
  std::string scenario, methods, out;
  std::vector<std::string> set;
  unsigned jobs = 0;
};

struct MethodRun {
  std::string method;
  experiment::Scenario sc;
  json metrics;
  std::string error;
  double wall_s = 0.0;
  bool moves_in_y = false;
  double y_lo = INFINITY, y_hi = -INFINITY, z_lo = INFINITY, z_hi = -INFINITY;  // ball and basket
  double x_lo = INFINITY, x_hi = -INFINITY;
};

bool ends_with(const std::string& m, const char* suffix) {
  const std::size_t n = std::char_traits<char>::length(suffix);
  return m.size() > n && m.compare(m.size() - n, n, suffix) == 0;
}
// A method with a redundancy level (-DIM, or -RMM: minimum reflected mass).
bool is_dim(const std::string& m) { return ends_with(m, "-DIM") || ends_with(m, "-RMM"); }

// A table cell: the metric with a fixed number of decimals, "-" when null (as the paper).
std::string cell(const json& j, const char* key, int decimals, double scale = 1.0) {
  if (!j.contains(key) || !j[key].is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, j[key].get<double>() * scale);
  return buf;
}
std::string raw(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", j[key].get<double>());
  return buf;
}
std::string csv_text(std::string s) {
  for (char& c : s) {
    if (c == ',' || c == '\n' || c == '"') c = ';';
  }
  return s;
}
std::string lock_cell(const json& j) {
  if (!j.value("safety_lock", false)) return "no";
  return "yes (" + (j["lock_reason"].is_string() ? j["lock_reason"].get<std::string>() : std::string("?")) + ")";
}
std::string gp_str(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("''") : std::string(1, c);
  return q + "'";
}

// The rows of the DIM table (and polar plot): every -DIM method and its counterpart without DIM.
bool in_dim_table(const std::vector<MethodRun>& runs, const MethodRun& r) {
  return is_dim(r.method) || std::any_of(runs.begin(), runs.end(), [&](const MethodRun& o) {
           return o.method == r.method + "-DIM" || o.method == r.method + "-RMM";
         });
}

void write_tables(const fs::path& dir, const std::vector<MethodRun>& runs) {
  std::ostringstream md, csv;
  md << "| method | LOI [Ns] | DRI [-] | BTI [ms] | F_max [N] | VME [m/s] | x̃ [m] | safety lock | caught |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  csv << "method,LOI_Ns,DRI,BTI_ms,F_max_N,VME_mps,x_err_m,safety_lock,lock_reason,success,error\n";
  for (const auto& r : runs) {
    const json& j = r.metrics;
    if (!r.error.empty()) {
      md << "| " << r.method << " | - | - | - | - | - | - | - | error: " << r.error << " |\n";
      csv << r.method << ",,,,,,,,,0," << csv_text(r.error) << "\n";
      continue;
    }
    md << "| " << r.method << " | " << cell(j, "LOI_Ns", 2) << " | " << cell(j, "DRI", 2) << " | " << cell(j, "BTI_ms", 0)
       << " | " << cell(j, "F_max_N", 1) << " | " << cell(j, "VME_mps", 2) << " | " << cell(j, "x_err_m", 3) << " | "
       << lock_cell(j) << " | " << (j.value("success", false) ? "yes" : "no") << " |\n";
    csv << r.method << ',' << raw(j, "LOI_Ns") << ',' << raw(j, "DRI") << ',' << raw(j, "BTI_ms") << ','
        << raw(j, "F_max_N") << ',' << raw(j, "VME_mps") << ',' << raw(j, "x_err_m") << ','
        << (j.value("safety_lock", false) ? 1 : 0) << ','
        << (j["lock_reason"].is_string() ? csv_text(j["lock_reason"].get<std::string>()) : std::string()) << ','
        << (j.value("success", false) ? 1 : 0) << ',' << csv_text(j.value("sim_error", std::string())) << "\n";
  }
  // The DIM table: every -DIM method and its counterpart without DIM, when run.
  std::vector<const MethodRun*> dim_rows;
  for (const auto& r : runs) {
    if (in_dim_table(runs, r)) dim_rows.push_back(&r);
  }
  if (std::any_of(runs.begin(), runs.end(), [](const MethodRun& r) { return is_dim(r.method); })) {
    std::ostringstream dcsv;
    md << "\n| method | ADIM [-] | m_u at impact [kg] | τ_max [Nm] | Σ τ_RMS [Nm] | F_max [N] | caught |\n"
       << "|---|---|---|---|---|---|---|\n";
    dcsv << "method,ADIM,m_u_impact_kg,tau_max_Nm,tau_rms_sum_Nm,F_max_N,success\n";
    for (const MethodRun* r : dim_rows) {
      const json& j = r->metrics;
      md << "| " << r->method << " | " << cell(j, "ADIM", 2) << " | " << cell(j, "m_u_impact_kg", 3) << " | "
         << cell(j, "tau_max_Nm", 1) << " | " << cell(j, "tau_rms_sum_Nm", 1) << " | " << cell(j, "F_max_N", 1) << " | "
         << (j.value("success", false) ? "yes" : "no") << " |\n";
      dcsv << r->method << ',' << raw(j, "ADIM") << ',' << raw(j, "m_u_impact_kg") << ',' << raw(j, "tau_max_Nm") << ','
           << raw(j, "tau_rms_sum_Nm") << ',' << raw(j, "F_max_N") << ',' << (j.value("success", false) ? 1 : 0) << "\n";
    }
    app::write_file_atomically(dir / "table_dim.csv", dcsv.str());
  }
  app::write_file_atomically(dir / "table.md", md.str());
  app::write_file_atomically(dir / "table.csv", csv.str());
}

std::string plot_forces(const fs::path& dir, const std::vector<MethodRun>& runs, double t_poc) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1100,650 font 'sans,10'\n"
     << "set datafile separator ','\nset datafile missing ''\nset grid\nset key top right\n"
     << "set title 'impact force F_z, synchronised by the impact (t = 0: first contact)'\n"
     << "set xlabel 't - t_c [s]'\nset ylabel 'F_z [N]'\nset xrange [-0.02:" << t_poc + 0.05 << "]\n"
     << "set arrow 1 from 0, graph 0 to 0, graph 1 nohead dt 2 lw 2 lc rgb 'red'\nplot ";
  bool first = true;
  double f_w = 0.981;
  for (const auto& r : runs) {
    if (!r.error.empty() || !r.metrics["t_contact_s"].is_number()) continue;
    const fs::path log = dir / r.method / "log.csv";
    const auto col = app::log_columns(log);
    f_w = r.sc.ball.mass_kg * 9.81;
    gp << (first ? "" : ", ") << gp_str(log.string()) << " every ::1 using ($" << col.at("t_s") << " - "
       << r.metrics["t_contact_s"].get<double>() << "):" << col.at("Fz_N") << " w l lw 1.5 t " << gp_str(r.method);
    first = false;
  }
  if (first) gp << "NaN t 'no method made contact'";
  gp << ", " << f_w << " w l dt 3 lc rgb 'black' t 'W_O'\n";
  return app::run_gnuplot(dir / "forces.gp", dir / "forces.png", gp.str());
}

std::string plot_dim_polar(const fs::path& dir, const std::vector<MethodRun>& runs) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1300,650 font 'sans,10'\n";
  // Data blocks: angle (deg, joint j at 360 (j-1)/7, closed polygon) and radius.
  auto block = [&](const std::string& name, const std::vector<double>& v) {
    gp << "$" << name << " << EOD\n";
    for (int j = 0; j <= 7; ++j) gp << 360.0 * (j % 7) / 7.0 << " " << v[static_cast<std::size_t>(j % 7)] << "\n";
    gp << "EOD\n";
  };
  block("lim", std::vector<double>(std::begin(app::kTauLimitNm), std::end(app::kTauLimitNm)));
  std::vector<std::string> names;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const json& j = runs[i].metrics;
    if (!runs[i].error.empty() || !j["tau_max_joint_Nm"].is_array() || !in_dim_table(runs, runs[i])) continue;
    block("max" + std::to_string(i), j["tau_max_joint_Nm"].get<std::vector<double>>());
    block("rms" + std::to_string(i), j["tau_rms_joint_Nm"].get<std::vector<double>>());
    names.push_back(std::to_string(i));
  }
  gp << "set polar\nset angles degrees\nset theta top clockwise\nset size square\nunset border\nunset xtics\nunset ytics\n"
     << "set rrange [0:90]\nset rtics 20\nset grid polar 360.0/7\nset ttics (";
  for (int j = 0; j < 7; ++j) gp << (j ? ", " : "") << "'J" << j + 1 << "' " << 360.0 * j / 7.0;
  gp << ")\nset key outside bottom center horizontal\nset multiplot layout 1,2 title 'joint torques against the limits "
        "(87 Nm joints 1-4, 12 Nm joints 5-7)'\n";
  for (const char* kind : {"max", "rms"}) {
    gp << "set title " << (std::string(kind) == "max" ? "'tau_{max} [Nm]'" : "'tau_{RMS} [Nm]'") << "\nplot $lim using 1:2 w l lw 3 lc rgb 'black' t 'tau_{lim}'";
    for (const auto& n : names) {
      gp << ", $" << kind << n << " using 1:2 w lp lw 2 pt 7 ps 0.6 t " << gp_str(runs[std::stoul(n)].method);
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return app::run_gnuplot(dir / "dim_polar.gp", dir / "dim_polar.png", gp.str());
}

// One plot command: each run's ball (dashed) and basket (solid) path in the (a, b) plane, with
// the basket at the contact instant marked.
void plot_path_pairs(std::ostringstream& gp, const fs::path& dir, const std::vector<MethodRun>& runs, const std::string& a,
                     const std::string& b) {
  gp << "plot ";
  bool first = true;
  int colour = 1;
  for (const auto& r : runs) {
    if (!r.error.empty()) continue;
    const fs::path log = dir / r.method / "log.csv";
    const auto col = app::log_columns(log);
    gp << (first ? "" : ", ") << gp_str(log.string()) << " every ::1 using " << col.at("ball_" + a + "_m") << ":"
       << col.at("ball_" + b + "_m") << " w l dt 2 lc " << colour << " t " << gp_str(r.method + " ball")
       << ", '' every ::1 using " << col.at(a + "_m") << ":" << col.at(b + "_m") << " w l lw 2 lc " << colour << " t "
       << gp_str(r.method + " basket");
    if (r.metrics["t_contact_s"].is_number()) {
      gp << ", '' every ::1 using ($" << col.at("t_s") << " >= " << r.metrics["t_contact_s"].get<double>() << " && $"
         << col.at("t_s") << " < " << r.metrics["t_contact_s"].get<double>() + 0.0005 << " ? $" << col.at(a + "_m")
         << " : NaN):" << col.at(b + "_m") << " w p pt 7 ps 1.5 lc " << colour << " notitle";
    }
    first = false;
    ++colour;
  }
  if (first) gp << "NaN t 'no trial ran'";
  gp << "\n";
}

std::string plot_paths(const fs::path& dir, const std::vector<MethodRun>& runs) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,700 font 'sans,10'\n"
     << "set datafile separator ','\nset datafile missing ''\nset grid\nset key outside right\n";
  double y_lo = INFINITY, y_hi = -INFINITY, z_lo = INFINITY, z_hi = -INFINITY, x_lo = INFINITY, x_hi = -INFINITY;
  for (const auto& r : runs) {
    y_lo = std::min(y_lo, r.y_lo), y_hi = std::max(y_hi, r.y_hi);
    z_lo = std::min(z_lo, r.z_lo), z_hi = std::max(z_hi, r.z_hi);
    x_lo = std::min(x_lo, r.x_lo), x_hi = std::max(x_hi, r.x_hi);
  }
  // 3-D trials (x moving more than 2 cm): the side view y-z and a top view x-y, side by side.
  const bool three_d = x_hi - x_lo > 0.02;
  if (three_d) gp << "set terminal pngcairo size 1400,650 font 'sans,10'\nset key inside top left font ',8'\nset multiplot layout 1,2\n";
  // Equal axes when the motion is really 2-D; a mostly vertical drop (y moving a few cm while z
  // falls half a metre) would be a thin sliver at equal scale, so y gets its own scale then.
  if (three_d) {
    gp << "set title 'y-z paths (side view): ball (dashed) and basket (solid)'\n";
  } else if (y_hi - y_lo >= 0.25 * (z_hi - z_lo)) {
    gp << "set size ratio -1\nset title 'y-z paths: ball (dashed) and basket (solid)'\n";
  } else if (std::isfinite(y_lo)) {
    const double mid = 0.5 * (y_lo + y_hi), half = std::max(0.6 * (y_hi - y_lo), 0.02);
    gp << "set xrange [" << mid - half << ":" << mid + half << "]\n"
       << "set title 'y-z paths: ball (dashed) and basket (solid); y axis stretched (mostly vertical motion)'\n";
  }
  gp << "set xlabel 'y [m]'\nset ylabel 'z [m]'\n";
  plot_path_pairs(gp, dir, runs, "y", "z");
  if (three_d) {
    gp << "set size noratio\nset autoscale x\nset title 'x-y paths (top view, axes not to scale): ball (dashed) and basket (solid)'\n"
       << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n";
    plot_path_pairs(gp, dir, runs, "x", "y");
    gp << "unset multiplot\n";
  }
  return app::run_gnuplot(dir / "paths.gp", dir / "paths.png", gp.str());
}

void setup_compare(CLI::App& sub) {
  auto o = std::make_shared<CompareOptions>();
  sub.add_option("scenario", o->scenario, "scenario file (configs/*.yaml)")->required();
  sub.add_option("--methods", o->methods, "comma-separated methods, e.g. FP-KL,VM-VIC,VM-VIC-DIM")->required();
  sub.add_option("--out", o->out, "output folder")->required();
  sub.add_option("--set", o->set, "override a scenario field, e.g. --set ball.restitution=0.5")->take_all();
  sub.add_option("--jobs", o->jobs, "parallel trials (default: all cores)")->check(app::integer_in(1, 1024));
  sub.callback([o] {
    const std::vector<std::string> methods = app::split_list(o->methods);
    if (methods.empty()) throw app::CommandError("--methods: no method given", 2);
    std::vector<MethodRun> runs;
    experiment::Overrides base;
    base = experiment::parse_overrides(o->set);
    for (const auto& m : methods) {
      if (std::any_of(runs.begin(), runs.end(), [&](const MethodRun& r) { return r.method == m; })) {
        throw app::CommandError("--methods: '" + m + "' given twice", 2);
      }
      experiment::Overrides ov = base;
      ov.emplace_back("method", m);
      MethodRun r;
      r.method = m;
      r.sc = experiment::load_scenario(o->scenario, ov);
      const auto& runnable = experiment::runnable_methods();
      if (std::find(runnable.begin(), runnable.end(), r.sc.method) == runnable.end()) {
        throw app::CommandError("method '" + m + "' cannot run yet", 2);
      }
      runs.push_back(std::move(r));
    }
    const fs::path dir(o->out);
    fs::create_directories(dir);
    const auto t0 = std::chrono::steady_clock::now();
    std::cerr << "compare: " << runs.size() << " methods of " << runs.front().sc.name << " ...\n";
    app::parallel_for(runs.size(), o->jobs ? o->jobs : app::default_jobs(), [&](std::size_t i) {
      MethodRun& r = runs[i];
      try {
        const experiment::TrialResult res = experiment::run_trial(r.sc);
        r.metrics = app::write_trial_outputs(res, r.sc, dir / r.method);
        r.wall_s = res.wall_s;
        if (!res.sim_error.empty()) r.error = "physics: " + res.sim_error;
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& row : res.log.rows) {
          lo = std::min(lo, row.ball_x_m.y());
          hi = std::max(hi, row.ball_x_m.y());
          for (const Eigen::Vector3d& p : {row.ball_x_m, row.x_m}) {
            r.x_lo = std::min(r.x_lo, p.x()), r.x_hi = std::max(r.x_hi, p.x());
            r.y_lo = std::min(r.y_lo, p.y()), r.y_hi = std::max(r.y_hi, p.y());
            r.z_lo = std::min(r.z_lo, p.z()), r.z_hi = std::max(r.z_hi, p.z());
          }
        }
        r.moves_in_y = hi - lo > 0.01;
      } catch (const std::exception& e) {
        r.error = e.what();
      }
    }, [&](std::size_t done, std::size_t n) {
      std::cerr << "compare: " << done << "/" << n << " methods done\n";
    });
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_tables(dir, runs);
    json timing = {{"wall_s", total_s}, {"methods", json::object()}};
    for (const auto& r : runs) timing["methods"][r.method] = r.wall_s;
    app::write_file_atomically(dir / "timing.json", timing.dump(2) + "\n");

    std::vector<std::string> plot_errors;
    auto note = [&](const char* what, const std::string& err) {
      if (!err.empty()) plot_errors.push_back(std::string(what) + ": " + err);
    };
    note("forces.png", plot_forces(dir, runs, runs.front().sc.poc.t_poc_s));
    if (std::any_of(runs.begin(), runs.end(), [](const MethodRun& r) { return is_dim(r.method); })) {
      note("dim_polar.png", plot_dim_polar(dir, runs));
    }
    if (std::any_of(runs.begin(), runs.end(), [](const MethodRun& r) { return r.moves_in_y; })) {
      note("paths.png", plot_paths(dir, runs));
    }
    std::ifstream table(dir / "table.md");
    std::cout << table.rdbuf();
    std::string failed;
    for (const auto& r : runs) {
      if (!r.error.empty()) failed += (failed.empty() ? "" : "; ") + r.method + ": " + r.error;
    }
    if (!failed.empty()) throw app::CommandError("some trials failed (" + failed + ")", 3);
    if (!plot_errors.empty()) {
      std::string s;
      for (const auto& e : plot_errors) s += (s.empty() ? "" : "; ") + e;
      throw app::CommandError("plots not written: " + s + " (tables and logs are written)", app::kExitOutputError);
    }
  });
}

const imacatch::app::CommandRegistrar reg{"compare",
                                          "run a scenario with several methods; tables and plots as the paper's", &setup_compare};

}  // namespace
