# Base scenario of the parking_lot campaign (config/campaigns/parking_lot.yaml sets duration,
# the wander of the speed setpoint and the initial roll of each run).
name: parking_lot
description: >
  Straight ahead on dry asphalt at 3.3 rad/s, nonlinear plant; from 3 s the wheel-speed
  setpoint wanders as a slow sinusoid (set per run by the campaign).
duration: 30.0
seed: 1
initial:
  wheel_speed: 3.3             # rad/s (table 5.1)
  heading_deg: 0.0
  roll_deg: 1.0
setpoints: []
speed_profile: {kind: sinusoid, t: 3.0, mean: 2.75, amplitude: 1.0, frequency_hz: 0.05}
surface:
  initial: dry_asphalt
parameters:
  plant:
    plant.fidelity: nonlinear
criteria:
  no_fall: true
