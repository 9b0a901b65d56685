# The heading judged on what the robot can know: its own estimate (the yaw gyro integrated,
# unicycle_analysis/drift.py), with the truth's drift from it reported beside the verdict.
# Format: unicycle_teleop/scenario.py.  The drift against the sensor model's envelope:
# docs/results/drift.md.
name: heading_drift
description: >
  Straight ahead at 3.3 rad/s with 1 deg of initial roll; heading step +20 deg at 20 s and
  back to 0 at 40 s; 60 s.  Heading judged on the robot's own estimate.
duration: 60.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints:
  - {t: 20.0, heading_deg: 20.0, label: heading step +20 deg}
  - {t: 40.0, heading_deg: 0.0, label: heading step back to 0}
criteria:
  no_fall: true
  settling_time: 6.0           # s after start and after each change
  max_abs_roll_deg: 5.0
  max_wheel_speed_error: 0.5   # rad/s
  # Heading: the robot has no heading sensor, so the controller is judged on its own
  # estimate (own estimate - setpoint, once settled); the truth's error adds the estimate's
  # drift, reported beside the verdict, not judged.  Measured in-process (baseline, seeds
  # 1-10): own estimate max 2.8-11.1 deg, RMS 0.8-2.2 deg (the 6 deg stiction zone of
  # default.yaml and hunting through the 2.5 N m dead band); truth max 3.2-19.0 deg,
  # RMS 1.2-11.2 deg, with 0.9-16.4 deg of drift at 60 s.
  max_estimate_heading_error_deg: 12.0
  max_rms_estimate_heading_error_deg: 3.0
  max_saturation_time: 1.0     # s per actuator
