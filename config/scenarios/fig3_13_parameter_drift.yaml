# Fig 3.13 / 3.14 (ch 3, "Bounding the Friction Model Parameters"): without excitation the
# MRAC friction estimate drifts; unbounded it goes negative (friction "assisting" the
# motion) and balance is lost (thesis: at t ~ 12 s); bounded c-hat >= 0 it holds.  Run
# with two compensators (unicycle_experiments.friction_figures, figures 3.13 and 3.14): MRAC
# Coulomb with error reset, bounding off / on.  Format: unicycle_teleop/scenario.py.
name: fig3_13_parameter_drift
description: >
  Straight ahead at 3.3 rad/s, 0.5 deg initial roll (little excitation: the yaw rate sits
  near 0, where the Coulomb regressor sgn(psi-dot) carries mostly noise), 40 s, with a
  raised adaptation gain, well inside the discrete limit (parameters below).
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 0.5
setpoints: []
parameters:
  friction_compensator:
    # Adaptation gain 10 x config/friction.yaml's 0.5, well inside the discrete limit
    # (docs/thesis.md#what-holds-for-the-discrete-mrac, unicycle_friction.mrac.
    # coulomb_gain_limit), where fig 3.13's slow drift would show.  At the configured 0.5
    # the unbounded estimate stays positive on this run.  Measured (mrac_unbounded, seeds
    # 1-3): gain 2 -> c-hat down to -0.14 ... -0.59 N m, gain 5 -> -1.05 ... -1.55 N m, in
    # short excursions with no trend, no fall (the table: docs/results/chapter3.md, tuning);
    # from gain 8 (2 of 3 seeds) the
    # estimate runs to the -20 N m clamp (friction.mrac.max_estimate), yaw rate ~800 deg/s
    # -- the loop going unstable, its own figure (friction_figures, adaptation_instability).
    friction.mrac.gain: 5.0
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.5
  max_saturation_time: 1.0     # s per actuator
