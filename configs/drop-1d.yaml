# The paper's reference 1-D drop (sec:exp1D): a 0.1 kg, Ø 62 mm hard-plastic ball released at rest
# from z = 0.67 m (ball centre, world = robot base frame) over the basket, which starts at
# z = 0.47 m; catching height 0.35 m; basket horizontal at the catch.
scenario: drop-1d
method: HOLD          # HOLD until the planners and the HQP controller land (issues 4, 5)
duration_s: 1.5
seed: 1

catch:
  height_m: 0.35

ball:
  mass_kg: 0.1
  radius_m: 0.031
  restitution: 0.6    # why: include/imacatch/sim/testbed.hpp (kDefaultRestitution)
  release_over_basket: true
  release_position_m: [0.0, 0.0, 0.67]   # x, y taken from the basket's start position
  release_velocity_mps: [0.0, 0.0, 0.0]
  release_time_s: 0.1

ft_sensor:            # ATI Mini45 read at 1 kHz
  noise_force_N: 0.0
  noise_torque_Nm: 0.0
  bandwidth_hz: 0.0   # 0 = no extra low-pass

poc:                  # paper sec:exp:robotparams (1-D values)
  t_poc_s: 0.2
  d_lim_m: 0.13
  force_threshold_N: 3.0

robot:
  safety: true
