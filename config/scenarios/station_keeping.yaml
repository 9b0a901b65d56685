# Station keeping while always rolling: the commander's hold mode from step 0
# (teleop.station_keeping.*, config/teleop.yaml; the strategy and its design:
# unicycle_teleop/station_keeping.py, docs/results/station_keeping.md).  The robot rolls a
# figure-eight at 2.5 rad/s, its heading swing centred on the entry heading (the
# turntable's rest point) and ramped in, steered by its own dead reckoning; the distance
# and the turntable are judged on the truth.
name: station_keeping
description: >
  Hold at the start for 120 s at 2.5 rad/s: a figure-eight (heading swing +-2.40 rad
  about the entry heading, period 51 s, nominal radius 5.95 m, 11.8 m from the entry
  point) steered by dead reckoning, turntable under its over-speed limit; nonlinear plant.
duration: 120.0                # s: about two figures
seed: 1
initial:
  wheel_speed: 2.5             # rad/s = teleop.station_keeping.wheel_speed
  heading_deg: 0.0
  roll_deg: 1.0                # excites the lateral loop, as straight.yaml
setpoints: []
criteria:
  no_fall: true
  # R = 1.2 x the nominal path's largest distance from the entry point, 11.8 m (ramp
  # included), rounded up to 0.5 m (design_figure_eight; the design table of
  # docs/results/station_keeping.md): the rest for the dead reckoning's drift from the
  # truth, which grows with the path (measured in that page's runs)
  max_distance_from_start: 14.5   # m
  max_abs_roll_deg: 5.0
  max_abs_turntable_speed: 15.0   # rad/s = plant.turntable_overspeed_limit
  max_overspeed_time: 0.0         # s
parameters:
  commander:
    teleop.station_keeping.hold_at_start: true
  plant:
    plant.fidelity: nonlinear
