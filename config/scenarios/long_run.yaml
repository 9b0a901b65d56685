# Ten-minute run at constant speed: a 600 s copy of `straight` with the turntable spin-up
# management on (unicycle_control.turntable_management; off in config/control.yaml, where it
# would cost the 40 s runs heading).  The long_runs campaign sets the speed, the duration and
# the management of each run.
name: long_run
description: >
  Start at 3.3 rad/s with 1 deg of roll, heading 0, held for 600 s: the turntable's
  spin-up over ten minutes (gyro-bias drift of the heading estimate, tire yaw friction).
duration: 600.0                # s
seed: 2
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0                # as straight: excites the lateral loop
setpoints: []
parameters:
  lateral_controller:
    lateral.turntable_management: true   # without it 600 s here reach 37.6 rad/s
criteria:
  no_fall: true
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
  max_overspeed_time: 0.0        # s
