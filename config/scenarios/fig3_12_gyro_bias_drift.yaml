# Measured (merged MRAC, seeds 1-2): without reset the robot falls at 3.4-3.5 s here; with
# the plant's default bias (0.002 rad/s, walk 0.0005) also at 3.4-3.5 s, and with no bias
# at all at 4.7-4.8 s -- the model error Delta of eq 3.92 (stiction, dead band, turntable
# coupling the linear reference model of eq 3.11 leaves out) is enough on its own; the
# bias brings the fall forward.  With reset: no fall, criteria passed.
# Fig 3.12 (ch 3, "The Reference Model in Implementation"): the yaw-rate gyro's slowly
# drifting bias drives an MRAC whose reference model propagates the tracking error forever
# unstable within seconds (thesis: 4-5 s); with the error reset every sample (eq 3.97, z = 1)
# it holds indefinitely.  Run with two compensators (unicycle_experiments.friction_figures,
# figure 3.12): MRAC Coulomb with bounding, reset off / reset z = 1.  Format:
# unicycle_teleop/scenario.py.
name: fig3_12_gyro_bias_drift
description: >
  Straight ahead at 3.3 rad/s with 1 deg of initial roll for 40 s; the yaw gyro's bias
  starts at 0.01 rad/s (0.6 deg/s) and random-walks at 0.002 rad/s/sqrt(s) (4x the
  plant's default walk: the drift of fig 3.12 within a short run).
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints: []
parameters:
  plant:
    robot.sensors.yaw_gyro_bias_initial: 0.01   # rad/s (default 0.002)
    robot.sensors.yaw_gyro_bias_walk: 0.002     # rad/s/sqrt(s) (default 0.0005)
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  # The compensator that holds (error reset) must pass these; the figure's verdict also
  # needs the one without reset to fail them (unicycle_experiments.friction_figures).
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.5
  max_saturation_time: 1.0     # s per actuator
