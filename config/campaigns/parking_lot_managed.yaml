# parking_lot (table 5.1) with the turntable spin-up management on (beyond the thesis):
# lateral.turntable_speed_gain = 0.1 rad per rad/s (unicycle_control.lateral).
# Same seed and factors as parking_lot: run i is the same run with the term on (a `value`
# factor draws nothing).
# Table 5.1's parking-lot runs (ch 5): straight ahead at Omega_ref = 3.3 rad/s on asphalt;
# the real wheel speed wandered 1-4.5 rad/s; runs of 21-39 s.  Thesis, 16 runs: 3 roll-overs,
# 6 stopped by the operator for turntable spin-up, 7 reached the edge of the lot.
#
# Our emulator has no slope or bumps to make the speed wander, so the wander is put into
# the setpoint: from 3 s on a slow sinusoid (0.03-0.15 Hz) of mean 2.5-3.0 and amplitude
# 0.5-1.5 rad/s, i.e. inside the 1-4.5 rad/s the robot saw.  Nonlinear three-body plant
# (the gyroscopic coupling of a spinning turntable is only there).  "Spin-up stop": the
# plant's turntable over-speed flag, |turntable speed| > plant.turntable_overspeed_limit
# (15 rad/s, config/plant.yaml), before any fall -- the run ends there (stop_on_spinup).
name: parking_lot_managed
description: >
  Turntable spin-up management on (lateral.turntable_speed_gain 0.1). Table 5.1:
  straight ahead on dry asphalt, setpoint 3.3 rad/s wandering 1-4.5 rad/s, 20-40 s, nonlinear plant; roll-overs, turntable spin-up stops, runs reaching the end.
base: parking_lot
seed: 51
runs: 64
failure: [fall, spinup]         # did not reach the end
stop_on_spinup: true
metrics: [end_time, peak_roll_deg, rms_roll_deg, max_abs_turntable_speed,
          heading_error_after_deg, wheel_speed_min, wheel_speed_max, distance]
criteria: {after: start}        # a pass: reached the end (no roll-over, no spin-up stop)
envelope: {x: speed_amplitude, y: speed_frequency}
thesis:
  source: table 5.1
  says: no spin-up management; six of the sixteen runs were aborted by the operator for
    turntable spin-up
factors:
  - {name: duration, target: duration, uniform: [20.0, 40.0], bins: 4}
  - {name: speed_mean, target: speed_profile.mean, uniform: [2.5, 3.0], bins: 2}
  - {name: speed_amplitude, target: speed_profile.amplitude, uniform: [0.5, 1.5], bins: 4}
  - {name: speed_frequency, target: speed_profile.frequency_hz, uniform: [0.03, 0.15], bins: 4}
  - {name: roll0_deg, target: initial.roll_deg, uniform: [-2.0, 2.0], bins: 2}
  - {name: k_tt, target: parameters.lateral_controller.lateral.turntable_speed_gain, value: 0.1}
