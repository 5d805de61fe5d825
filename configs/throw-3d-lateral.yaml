# Catching in 3-D (issue 18): the paper's y-z throw (throw-2d.yaml: apex 0.83-0.98 m,
# 0.96-1.19 m of travel in y) with a lateral component: the release's x velocity is drawn
# uniformly in +-0.44 m/s, so the ball crosses the 0.35 m catching height up to +-0.30 m to either
# side of the basket's start plane x = 0.45 m (0.68 s of flight). Seen by two event cameras
# (perception.cameras: 2, each its own EROS + PUCK, pinhole calibrations fitted on 30 noisy pairs
# in the catching volume, fused by triangulation) into the 3-D Kalman filter with gravity input.
# The basket faces the ball at the catch (planner.orient_basket; --set planner.orient_basket=false
# keeps it horizontal). The catching point is the reachable region's nearest point to the ball's
# crossing, within the capture radius (catch.capture_radius_m, default: basket half size - 2 ball
# radii = 0.088 m): the box of the planner and the reach radius below. The thrower 1.5-2.5 m from
# the robot is configs/throw-3d.yaml.
# Every seed draws the release uniformly within the ranges below.
scenario: throw-3d-lateral
method: VM-VIC
duration_s: 2.5
seed: 1

catch:
  height_m: 0.35
  # Catching points at most 0.74 m (x-y) from the base's z axis: beyond it the stretched arm
  # cannot brake the catch velocity inside its joint box (joint 2 runs into its end stop, or the
  # observer's reflex trips). Identified (README, "3-D catching"): the smallest robust loss
  # (misses + 10 x locks, worst of R and R +- 0.01 m) over R = 0.66-0.80 m on seeds 1-100
  # (direct perception, facing); 0.73-0.75 m tie at 0 and the plateau's centre is taken. Checked
  # on seeds 101-200 and with event perception. The static reach of `imacatch pose-capacity
  # configs/throw-3d-lateral.yaml --reach` (horizontal poses) is 0.765-0.778 m.
  reach_radius_m: 0.74

ball:
  mass_kg: 0.1
  radius_m: 0.031
  release_over_basket: false
  release_position_m: [0.45, -1.3, 0.3]
  release_velocity_mps: [0.0, 1.57, 3.43]
  release_time_s: 0.1
  randomize:            # uniform +- per component, from the seed
    position_m: [0.0, 0.05, 0.03]
    velocity_mps: [0.44, 0.1, 0.12]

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
  q0_rad: [-1.754404, 0.995841, 1.165251, -1.806890, 2.100256, 1.105038, -1.677807]

controller:             # the HQP catching controller (sec:method_hqp)
  # CLIK rhs += f * xdot_d. eq:min_kyn_clik as printed (f = 0) lags a moving reference by
  # xdot_d / K_p (22 mm at 1 m/s with K_H = 45); f = 1 tracks it (README: both tables).
  velocity_feedforward: 1.0

planner:
  orient_basket: true     # the basket normal against the predicted incoming velocity at t_c
  interpolation: linear   # 100 Hz plan -> 1 kHz reference: linear (default) | euler
  fp_profile: step        # FP: the reference steps to the predicted point (paper) | time_optimal

perception:
  mode: events
  camera: drop_cam
  cameras: 2              # two event cameras (stereo_* keys: defaults, scenario.hpp)
  event_scene: full # events: full = robot, basket, ball and floor in the event stream; ball = the ball alone (faster)
  rate_hz: 500
  noise_m: 0.002
  latency_s: 0.0
  dropout: 0.0

estimator:
  filter: 3d            # [p, pdot] per axis, gravity input on z
  accel_noise_psd: 0.001
  measurement_sigma_m: 0.002
