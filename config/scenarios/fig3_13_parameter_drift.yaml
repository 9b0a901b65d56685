# Fig 3.13 / 3.14 (ch 3, "Bounding the Friction Model Parameters"): without excitation the
# MRAC friction estimate drifts; unbounded it goes negative (friction "assisting" the
# motion) and balance is lost (thesis: at t ~ 12 s); bounded c-hat >= 0 it holds.  Run
# with two compensators (unicycle_bringup.friction_figures, figures 3.13 and 3.14): MRAC
# Coulomb with error reset, bounding off / on.  Format: unicycle_teleop/scenario.py.
name: fig3_13_parameter_drift
description: >
  Straight ahead at 3.3 rad/s, upright start (little excitation: the yaw rate sits near 0,
  where the Coulomb regressor sgn(psi-dot) carries only noise), 40 s.
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 0.5
setpoints: []
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.5
  max_saturation_time: 1.0     # s per actuator
