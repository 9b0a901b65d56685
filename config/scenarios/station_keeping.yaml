# Station keeping while always rolling: the commander's hold mode from step 0
# (teleop.station_keeping.*, config/teleop.yaml; the strategy and its design:
# unicycle_teleop/station_keeping.py, docs/results/station_keeping.md).  The robot rolls a
# figure-eight about its start at 0.5 rad/s, steered by its own dead reckoning; the
# distance is judged on the truth.
name: station_keeping
description: >
  Hold at the start for 120 s at 0.5 rad/s: a figure-eight (heading swing +-2.40 rad,
  period 64 s, nominal radius 1.49 m) steered by dead reckoning; nonlinear plant.
duration: 120.0                # s: about two figures
seed: 1
initial:
  wheel_speed: 0.5             # rad/s = teleop.station_keeping.wheel_speed
  heading_deg: 0.0
  roll_deg: 1.0                # excites the lateral loop, as straight.yaml
setpoints: []
criteria:
  no_fall: true
  # R = the figure's nominal radius 1.49 m (design_figure_eight, printed by
  # `station-keeping` in docs/results/station_keeping.md) + 0.5 m for the dead
  # reckoning's drift from the truth over 120 s (measured 0.3-0.7 m, seeds 1-3) and the
  # heading loop's ripple (+-5 deg on a ~1.3 m lever arm: 0.1 m)
  max_distance_from_start: 2.0   # m
  max_abs_roll_deg: 5.0
parameters:
  commander:
    teleop.station_keeping.hold_at_start: true
  plant:
    plant.fidelity: nonlinear
