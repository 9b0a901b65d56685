# Turntable spin-up at speed on the nonlinear plant (ch 5: 6 of the 16 parking-lot runs,
# table 5.1, stopped because the turntable spun up; the spinning turntable couples roll and
# pitch gyroscopically, which the controllers were not designed for).
name: high_speed
description: >
  Nonlinear three-body plant. Start at 3.3 rad/s, ramp to 5.5 rad/s over 5-10 s (near the
  5.7 rad/s A/D limit), hold to 60 s at heading 0; a 20 deg heading step at 30 s. Shows
  the turntable speed growing under the sustained yaw torque and its gyroscopic coupling.
duration: 60.0                 # s
seed: 7
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints:
  - t: 5.0
    wheel_speed: 5.5
    ramp: 5.0
    label: ramp to 5.5 rad/s
  - t: 30.0
    heading_deg: 20.0
    label: heading step +20 deg
parameters:
  plant:
    plant.fidelity: nonlinear
criteria:
  no_fall: true
  settling_time: 6.0
  max_abs_roll_deg: 6.0
  max_wheel_speed_error: 0.6   # rad/s, once settled
  max_saturation_time: 1.0     # s per actuator
  # turntable speed is what this scenario shows; bounded by the plant's over-speed limit
  max_abs_turntable_speed: 15.0
