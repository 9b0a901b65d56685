# Ten-minute parking-lot wander (table 5.1's runs made long): the base of the
# long_runs_wander campaign.  As parking_lot: straight ahead on dry asphalt, nonlinear
# three-body plant, from 3 s the wheel-speed setpoint wanders as a slow sinusoid of mean
# 2.75 and amplitude 1 rad/s (inside the 1-4.5 rad/s the robot saw), period 20 s.  The
# turntable spin-up management is on, as in long_run (the campaign sets it per run).
name: long_run_wander
description: >
  Straight ahead on dry asphalt at 3.3 rad/s, nonlinear plant, for 600 s; from 3 s the
  wheel-speed setpoint wanders 1.75-3.75 rad/s (0.05 Hz sinusoid).
duration: 600.0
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
  lateral_controller:
    lateral.turntable_management: true
criteria:
  no_fall: true
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
  max_overspeed_time: 0.0        # s
