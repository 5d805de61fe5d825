# Catching in 3-D (issue 18): a thrower 1.5-2.5 m from the robot (ball.throw.distance_from:
# base; the horizontal distance from the base's z axis to the release) aims at the catching
# point; every seed draws the distance, the release height, the apex above the release and the
# aim's offsets (lateral +-0.30 m across the throw, +-0.05 m along it) uniformly in the ranges of
# `ball.throw` (experiment/thrower.hpp), and the release velocity follows: the ball's centre
# crosses the catching plane (0.35 m + radius) exactly at the offset aim point. The release
# height and apex are the paper's throws' (released near z = 0.3 m, its Kalman guess; apex
# 0.84-0.98 m): the thrower throws as the paper's did, from further away. The thrower
# stands on the radial line through the aim point (bearing -31 deg), 0.92-1.92 m beyond it, so
# the lateral spread is tangential to the robot (joint 1 covers it) and the along-throw spread
# radial, where the Panda's speed capacity falls off fast (imacatch pose-capacity --search:
# score >= 0.73 for x 0.35-0.65 m at y = -0.3 m, none beyond 0.75 m). The throws arrive at
# 3.3-4.4 m/s (README "3-D catching": the physics of the arrival speed).
# Perception: two event cameras (each its own EROS + PUCK, 3x4 pinhole calibrations fitted on 30
# noisy pairs, fused by triangulation) into the 3-D Kalman filter with gravity input. Placement by
# scripts/stereo_placement.py (README "3-D catching"): every flight point inside 0.85 of both
# images, never seen against the grey floor, rays meeting at 70-110 deg at the target (the
# flights' bounding-box centre, also where PUCK's ball radius is taken), the nearest such pair.
# The calibration cube (half size 0.8 m) spans the farthest throw's 1.64 m run in x. The lateral
# throws of the paper's y-z geometry are configs/throw-3d-lateral.yaml.
scenario: throw-3d
method: VM-VIC
duration_s: 2.5
seed: 1

catch:
  height_m: 0.35

ball:
  mass_kg: 0.1
  radius_m: 0.031
  release_over_basket: false
  release_time_s: 0.1
  throw:
    aim_m: [0.5, -0.3, 0.35]          # nominal catching point (imacatch pose-capacity --search --y -0.3)
    bearing_deg: -31.0                # aim -> thrower: radial, away from the robot's base
    distance_m: [1.5, 2.5]
    distance_from: base               # from the robot's base (the thrower "1.5-2.5 m away"); aim: from the aim point
    release_height_m: [0.27, 0.33]    # the paper's throws: released near z = 0.3 m (its Kalman guess) ...
    apex_above_release_m: [0.55, 0.65] # ... rising to 0.84-0.98 m (here 0.82-0.98 m)
    lateral_m: 0.3
    along_m: 0.05

ft_sensor:
  noise_force_N: 0.0
  noise_torque_Nm: 0.0
  bandwidth_hz: 0.0

poc:                    # paper sec:exp:robotparams, multi-axis values
  t_poc_s: 0.15
  d_lim_m: 0.09
  force_threshold_N: 3.0
  stiffness_model: ""

robot:
  safety: true
  q0_rad: [0.633045, 1.107664, -1.344527, -2.003017, -1.924175, 1.192441, -1.498597]  # (0.5, -0.3, 0.47): pose-capacity --search --y -0.3

controller:             # the HQP catching controller (sec:method_hqp)
  # CLIK rhs += f * xdot_d. eq:min_kyn_clik as printed (f = 0) lags a moving reference by
  # xdot_d / K_p (22 mm at 1 m/s with K_H = 45); f = 1 tracks it (README: both tables).
  velocity_feedforward: 1.0
  # The share of Franka's EE speed limits (1.7 m/s, 2.5 rad/s) the planner and the CLIK may use.
  # Identified (scripts/identify_speed_fraction.py --seed 2001 --trials 400 --set
  # perception.mode=direct; README "3-D catching"): misses + 10 locks + trials within 10 % of a
  # safety limit, worst of f and its 0.05 neighbours; checked on event seeds 1 and 1001.
  cartesian_speed_fraction: 0.6

planner:
  orient_basket: true     # the basket normal against the predicted incoming velocity at t_c (false: horizontal)
  interpolation: linear   # 100 Hz plan -> 1 kHz reference: linear (default) | euler
  fp_profile: step        # FP: the reference steps to the predicted point (paper) | time_optimal

perception:
  mode: events            # direct: noisy 3-D positions at 500 Hz (rate_hz, noise_m)
  camera: drop_cam
  cameras: 2              # A beyond the thrower's side, B beside the robot (scripts/stereo_placement.py)
  stereo_a_position_m: [2.5, -2.0, 0.3]
  stereo_b_position_m: [-0.75, -1.5, 0.5]
  stereo_target_m: [1.23, -0.66, 0.62]  # the flights' bounding-box centre
  stereo_calibration_half_extent_m: 0.8
  event_scene: full # events: full = robot, basket, ball and floor in the event stream; ball = the ball alone (faster)
  rate_hz: 500
  noise_m: 0.002
  latency_s: 0.0
  dropout: 0.0

estimator:
  filter: 3d            # [p, pdot] per axis, gravity input on z
  accel_noise_psd: 0.001
  measurement_sigma_m: 0.002
