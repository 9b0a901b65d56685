# Fig 3.10 (ch 3, "Performance of the Neural Network Friction Compensator"): the network
# (eq 3.23-3.27), trained on line on the eq 3.12 teacher, tracks its teacher (training error
# falls within seconds) but regulates roll worse than MRAC with dither (eq 3.114).
# Figures: unicycle_experiments.friction_figures.  Format: unicycle_teleop/scenario.py.
name: fig3_10_neural_network
description: >
  Straight ahead at 3.3 rad/s with 1 deg of initial roll; heading step +10 deg at 15 s;
  hold to 40 s.
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints:
  - {t: 15.0, heading_deg: 10.0, label: heading step +10 deg}
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  settling_time: 6.0
  max_abs_roll_deg: 5.0
  max_saturation_time: 1.0     # s per actuator
