#pragma once
// What a pre-impact test observes of the pipeline, tick by tick (test_pre_impact.cpp on the
// testbed, test_pipeline_rigid_arm.cpp on the analytic rigid arm): the virtual ball's impact is
// injected 40 ms after the first tick at or after the predicted t_c.
#include <algorithm>
#include <cmath>

#include "imacatch/catcher/pipeline.hpp"

namespace imacatch::test {

inline constexpr double kImpactAfterTc = 0.04;

struct PreImpactObserved {
  double t_c = NAN;                 // the last prediction's t_c
  double t_poc = NAN;               // first POC tick
  bool poc_by_force = false;
  double t_hold = NAN;              // first hold tick (PreImpact::hold)
  double t_impact = NAN;            // when the injected impact starts
  double zd_at_tc = NAN, zd_before_impact = NAN, max_vd_in_hold = 0.0;
  double kp_before_impact = NAN, kp_after_impact = NAN;
  bool replanned_in_hold = false;
  bool level_on_before_impact = false, level_on_after_impact = true;

  bool impact_active(double t_s) const { return std::isfinite(t_impact) && t_s >= t_impact; }

  // Call after every tick with the pipeline's state.
  void record(const catcher::PipelineState& s) {
    if (s.has_prediction) t_c = s.prediction.t_c;
    if (std::isnan(t_poc) && s.phase == catcher::PipelinePhase::POC) {
      t_poc = s.t_s;
      poc_by_force = s.poc_by_force;
    }
    if (std::isnan(t_hold) && s.holding) {
      t_hold = s.t_s;
      zd_at_tc = s.reference.x_d.z();
    }
    if (std::isnan(t_impact) && s.has_prediction && s.t_s >= s.prediction.t_c) {
      t_impact = s.t_s + kImpactAfterTc;
      if (std::isnan(zd_at_tc)) zd_at_tc = s.reference.x_d.z();
    }
    if (std::isfinite(t_impact) && s.t_s < t_impact) {
      level_on_before_impact = s.reference.dim_enabled;
      zd_before_impact = s.reference.x_d.z();
      kp_before_impact = s.reference.K_p(2);
      if (s.holding) {
        max_vd_in_hold = std::max(max_vd_in_hold, s.reference.xdot_d.head<3>().norm());
        replanned_in_hold = replanned_in_hold || s.replanned;
      }
    }
    if (std::isfinite(t_impact) && s.t_s >= t_impact + 0.01) {
      kp_after_impact = s.reference.K_p(2);
      level_on_after_impact = s.reference.dim_enabled;
    }
  }
};

}  // namespace imacatch::test
