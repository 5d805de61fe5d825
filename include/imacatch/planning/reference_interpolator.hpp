#pragma once
// The middle layer (sec:Planner and Controller parameters): turns the 100 Hz plan into a
// continuous 1 kHz reference for the HQP controller.
//
// Within a plan, velocity is linear between the knots u_0 = v0 (the reference velocity at t0,
// where the interpolator was when the plan was made), u_{i+1} = v_i at t0 + (i+1) dt, and the
// position is its exact integral (trapezoid per sample). A new plan starts from the state the
// interpolator is at, so position and velocity are continuous at plan switches, and the
// acceleration never exceeds a_max (|v_i - v_{i-1}| <= a_max dt in the QP). The trapezoid
// differs from the planner's Euler positions by dt (v_prev - v_i)/2 per sample; re-planning every
// Delta t_p absorbs it, leaving at most a_max dt^2 / 2 (0.3 mm) after the final (frozen) plan.
// After the plan's end the reference brakes to rest at a_brake (a catch that does not happen
// must not drive the basket on at the ball's velocity). sample() allocates nothing.
//
// Mode euler: the reference is the plan's own Euler trajectory, x = x_i + v_i (t - t_i), xdot = v_i
// (piecewise-constant velocity, steps of at most a_max dt at the samples, position continuous and
// exactly the planner's at every sample: no lag for the next plan to make up). Smoothness against
// exactness; linear is the default.
#include "imacatch/planning/plan_types.hpp"

namespace imacatch::planning {

enum class InterpolationMode { linear, euler };

class ReferenceInterpolator {
public:
  ReferenceInterpolator(int T_max, const Vec6& a_brake,
                        InterpolationMode mode = InterpolationMode::linear);

  void reset(const ReferenceState& s) noexcept;  // no plan: brake from s
  void load(const Plan& p) noexcept;             // p.T <= T_max (longer plans are truncated)
  ReferenceState sample(double t) const noexcept;
  double plan_end() const noexcept { return t0_ + T_ * dt_; }
  bool past_end(double t) const noexcept { return t > plan_end(); }

private:
  int T_ = 0;
  double t0_ = 0.0, dt_ = 0.01;
  Eigen::Matrix<double, 6, Eigen::Dynamic> u_, xk_;  // knot velocities / positions, T_max + 1
  Vec6 a_brake_;
  InterpolationMode mode_;
};

}  // namespace imacatch::planning
