# Surface transitions at about 3 rad/s (ch 5): tile <-> 1/4 inch rubber mat and pebbled
# paving <-> rubber mat; the thesis's robot failed about 1 time in 11.  Each run switches
# the floor under the robot at a random time (the plant's surface switch: the contact
# point's surface changes at once, as crossing a mat's edge) at a random speed.
# Failure = a fall (the thesis counts the transitions the robot did not survive).
name: surface_transitions
description: >
  Randomized surface transitions (tile <-> rubber mat, pebbled paving <-> rubber mat) at
  2.5-3.5 rad/s, switch 8-14 s into a 24 s run; failure = fall (thesis: about 1 in 11).
base: surface_transition
seed: 11
runs: 120
failure: [fall]
metrics: [max_abs_roll_deg, rms_roll_deg, max_abs_turntable_speed, heading_error_max_deg]
factors:
  - {name: pair, target: surface.pair,
     choice: [tile->rubber_mat, rubber_mat->tile, pebbled_paving->rubber_mat,
              rubber_mat->pebbled_paving]}
  - {name: t_switch, target: surface.transition_t, uniform: [8.0, 14.0], bins: 3}
  - {name: speed, target: initial.wheel_speed, uniform: [2.5, 3.5], bins: 4}
  - {name: roll0_deg, target: initial.roll_deg, uniform: [-1.5, 1.5], bins: 2}
  - {name: duration, target: duration, value: 24.0}
