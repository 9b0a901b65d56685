# Cold start of the MRAC laws (not a thesis figure; the thesis's laws start from the nominal
# model, eq 3.124): the conditions of fig 3.15-3.16 (4 rad/s on tile, the push at 20 s),
# held for 120 s, so that each law's estimate can converge from zero and from twice the
# plant's true parameter (unicycle_experiments.friction_figures, figure cold_start: the
# runs, the starts and what "converged" means).  Format: unicycle_teleop/scenario.py.
name: cold_start
description: >
  Straight ahead at 4.0 rad/s with 1 deg of initial roll; at 20 s a 60 N sideways push at
  0.9 m for 0.15 s (as fig3_15_16_friction_models); hold to 120 s.
duration: 120.0                # s
seed: 1
initial:
  wheel_speed: 4.0             # rad/s (friction_figures.COLD_SPEED)
  heading_deg: 0.0
  roll_deg: 1.0
setpoints: []
disturbances:
  - {t: 20.0, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.15,
     label: sideways push}
parameters:
  friction_compensator:
    # the Papadopoulos scrubbing gain of fig3_15_16_friction_models (its comment: why)
    friction.mrac.gain_k2: 2.0
criteria:
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.5
  max_saturation_time: 1.0     # s per actuator
