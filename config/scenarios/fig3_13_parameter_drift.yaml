# Fig 3.13 / 3.14 (ch 3, "Bounding the Friction Model Parameters"): without excitation the
# MRAC friction estimate drifts; unbounded it goes negative (friction "assisting" the
# motion) and balance is lost (thesis: at t ~ 12 s); bounded c-hat >= 0 it holds.  Run
# with two compensators (unicycle_experiments.friction_figures, figures 3.13 and 3.14): MRAC
# Coulomb with error reset, bounding off / on.  Format: unicycle_teleop/scenario.py.
name: fig3_13_parameter_drift
description: >
  Straight ahead at 3.3 rad/s, 0.5 deg initial roll (little excitation: the yaw rate sits
  near 0, where the Coulomb regressor sgn(psi-dot) carries mostly noise), 40 s, with a
  high adaptation gain (parameters below).
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 0.5
setpoints: []
parameters:
  friction_compensator:
    # Adaptation gain 40 x config/friction.yaml's 0.5: with the default gain the unbounded
    # estimate never leaves [0.9, 1.7] N m on this run (the tire friction keeps it up); the
    # thesis's gain is not printed.  Measured (seeds 1-3): gain 5 -> c-hat down to -1.4 N m,
    # roll RMS 0.6 deg (holds); 10 -> -20 N m (the max_estimate clamp) on 2 of 3 seeds,
    # roll RMS 6-7.5 deg; 20 -> -20 N m on every seed, max |roll| 15-16 deg, RMS 7.2-7.5
    # deg; bounded at gain 20: RMS 0.45-0.53 deg.
    friction.mrac.gain: 20.0
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.5
  max_saturation_time: 1.0     # s per actuator
