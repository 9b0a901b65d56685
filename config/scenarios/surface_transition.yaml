# Surface transition at ~3 rad/s (ch 5: tile <-> 1/4 inch rubber mat, about 1 failure in
# 11 with the adaptive compensator).  Format: unicycle_teleop/scenario.py; surfaces and
# their (assumed) friction scales: unicycle_plant/surfaces.py.
name: surface_transition
description: >
  Straight ahead at 3.0 rad/s (0.74 m/s) on the tiled lab floor; the 1/4 inch rubber mat
  starts at x = 11 m (reached after ~15 s); carry on over the mat to 30 s.
duration: 30.0                 # s
seed: 1
initial:
  wheel_speed: 3.0             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0                # as straight.yaml: a perfectly upright start never moves the
                               # stuck tire and turntable (linear plant, no floor roughness)
  pitch_deg: 0.0
setpoints: []
surface:
  initial: tile                # tiled floor, 55 psi (robot.tire)
  tire_pressure_psi: 55.0
ground_map:
  - {surface: rubber_mat, x_min: 11.0}     # half plane x >= 11 m: the mat
criteria:
  # Measured in-process (baseline compensator C = 1.25 N m, tuned for tile at 4 rad/s,
  # eq 2.14; seeds 1-10): the mat is met at t = 14.9 s; roll RMS 0.41-0.44 deg on tile,
  # 1.1-1.25 deg on the mat (the compensator now under-cancels 1.6 x the tire friction:
  # more stiction, a roll/heading limit cycle through the dead band), over the run
  # 0.86-0.91 deg; max |roll| 2.2-2.3 deg; |heading| up to ~20 deg on the mat (not judged:
  # the point is surviving the transition, as in ch 5); turntable 8-12.8 rad/s.
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.2
  max_wheel_speed_error: 0.3   # rad/s, once settled
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
  max_saturation_time: 1.0     # s per actuator
