# Fig 4.15/4.16 on the robot: the LTI'd LQG (roll and Omega*psidot measured, z-space
# observer, eq 4.135-4.144) under a sinusoidal wheel speed.  The thesis's
# 2.1 + 2 sin(0.5 2 pi t) dips to 0.1 rad/s, below the 0.5 rad/s setpoint floor: shifted up.
name: fig4_15_lqg
description: >
  lti_lqg lateral law. 2.6 rad/s, then from 5 s the wheel-speed setpoint
  2.6 + 2 sin(2 pi 0.5 (t - 5)) rad/s to 40 s. Heading 0.
duration: 40.0                 # s
seed: 6
initial:
  wheel_speed: 2.6             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints: []
speed_profile: {kind: sinusoid, t: 5.0, mean: 2.6, amplitude: 2.0, frequency_hz: 0.5}
parameters:
  lateral_controller:
    lateral.law: lti_lqg
  friction_compensator:
    # pinned to eq 2.14 without the turntable layer, the compensator its bound was measured
    # with (the default MRAC gives 15.6-19.6 deg on seeds 1, 2, 6: docs/results/chapter4.md)
    friction.method: baseline
    friction.turntable_model: false
criteria:
  no_fall: true
  max_abs_roll_deg: 15.0       # measured 12-13 deg on the linear plant (seeds 1, 2, 6): the
                               # LQG is marginal on the plant (roll from two outputs only)
  max_saturation_time: 1.0
  max_abs_turntable_speed: 15.0
