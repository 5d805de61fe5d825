#include "imacatch/metrics/trial_log.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>

namespace imacatch::metrics {

const char* to_string(Phase p) { return p == Phase::POC ? "POC" : "PRC"; }

namespace {
void put(std::ostream& out, double v) {
  if (std::isnan(v)) return;  // empty field = not available
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  out << buf;
}
void put3(std::ostream& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    out << ',';
    put(out, v[i]);
  }
}
}  // namespace

void write_csv(const TrialLog& log, std::ostream& out) {
  out << "t_s,phase,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,xd_m,yd_m,zd_m,ball_x_m,ball_y_m,ball_z_m,"
         "ball_vx_mps,ball_vy_mps,ball_vz_mps,Fx_N,Fy_N,Fz_N,in_contact,Kp_z";
  for (int j = 1; j <= 7; ++j) out << ",tau" << j << "_Nm";
  out << ",w_fd";
  for (int j = 1; j <= 7; ++j) out << ",tau_cmd" << j << "_Nm";
  out << ",safety_locked";
  for (int j = 1; j <= 7; ++j) out << ",q" << j << "_rad";
  out << ",ball_est_x_m,ball_est_y_m,ball_est_z_m,xc_est_x_m,xc_est_y_m,xc_est_z_m,tc_est_s,Kd_z,measurement\n";
  for (const auto& r : log.rows) {
    put(out, r.t_s);
    out << ',' << to_string(r.phase);
    put3(out, r.x_m);
    put3(out, r.v_mps);
    put3(out, r.xd_m);
    put3(out, r.ball_x_m);
    put3(out, r.ball_v_mps);
    put3(out, r.F_N);
    out << ',' << (r.in_contact ? 1 : 0) << ',';
    put(out, r.Kp_z);
    for (double t : r.tau_Nm) {
      out << ',';
      put(out, t);
    }
    out << ',';
    put(out, r.w_fd);
    for (double t : r.tau_cmd_Nm) {
      out << ',';
      put(out, t);
    }
    out << ',' << (r.safety_locked ? 1 : 0);
    for (double q : r.q_rad) {
      out << ',';
      put(out, q);
    }
    put3(out, r.ball_est_m);
    put3(out, r.xc_est_m);
    out << ',';
    put(out, r.tc_est_s);
    out << ',';
    put(out, r.Kd_z);
    out << ',' << (r.measurement ? 1 : 0) << '\n';
  }
}

}  // namespace imacatch::metrics
