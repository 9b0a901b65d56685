# A sideways push the controllers recover from (disturbances are scriptable from
# scenarios).  Format: unicycle_teleop/scenario.py; events: unicycle_plant/disturbances.py.
name: push
description: >
  Straight ahead at 3.3 rad/s; at 10 s a 60 N push to the left at 0.9 m (the centre of
  mass height, ch 5) for 0.15 s (8.1 N s m of roll impulse, roll rate -0.17 rad/s); at
  20 s a yaw push of 5 N m for 0.2 s; recover and hold to 30 s.
duration: 30.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 0.0
  pitch_deg: 0.0
setpoints: []
disturbances:
  - {t: 10.0, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.15,
     label: sideways push}
  - {t: 20.0, kind: push, yaw_torque: 5.0, duration: 0.2, label: yaw push}
criteria:
  no_fall: true
  settling_time: 6.0           # s after start
  # Measured in-process (baseline compensator, tile, seeds 1-10): max |roll| 2.9-3.3 deg
  # (the push itself), turntable <= 6.8 rad/s.  Larger pushes (same 0.15 s, seeds 1-3):
  # 100 N -> 4.1 deg, 150 N -> 5.6 deg, 200 N -> 6.9 deg, 250 N -> 8.2 deg, all recovered.
  max_abs_roll_deg: 5.0
  max_wheel_speed_error: 0.3   # rad/s, once settled
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
  max_saturation_time: 1.0     # s per actuator
