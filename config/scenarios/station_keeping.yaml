# Station keeping while always rolling: the commander's hold mode from step 0
# (teleop.station_keeping.*, config/teleop.yaml; the strategy and its design:
# unicycle_teleop/station_keeping.py, docs/results/station_keeping.md).  The robot rolls a
# figure-eight about its start at 1.0 rad/s, steered by its own dead reckoning; the
# distance is judged on the truth.
name: station_keeping
description: >
  Hold at the start for 120 s at 1.0 rad/s: a figure-eight (heading swing +-2.40 rad,
  period 64 s, nominal radius 2.97 m) steered by dead reckoning; nonlinear plant.
duration: 120.0                # s: about two figures
seed: 1
initial:
  wheel_speed: 1.0             # rad/s = teleop.station_keeping.wheel_speed
  heading_deg: 0.0
  roll_deg: 1.0                # excites the lateral loop, as straight.yaml
setpoints: []
criteria:
  no_fall: true
  # R = 1.5 x the figure's nominal radius 2.97 m, rounded up to 0.1 m (design_figure_eight; the design table
  # of docs/results/station_keeping.md): the rest for the dead reckoning's drift from
  # the truth over 120 s, which grows with the path (measured in that page's runs)
  max_distance_from_start: 4.5   # m
  max_abs_roll_deg: 5.0
parameters:
  commander:
    teleop.station_keeping.hold_at_start: true
  plant:
    plant.fidelity: nonlinear
