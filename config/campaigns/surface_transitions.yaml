# Surface transitions at about 3 rad/s (ch 5): tile <-> 1/4 inch rubber mat and pebbled
# paving <-> rubber mat; the thesis's robot failed about 1 time in 11.  Each run switches
# the floor under the robot at a random time (the plant's surface switch: the contact
# point's surface changes at once, as crossing a mat's edge) at a random speed.
# Failure = a fall (the thesis counts the transitions the robot did not survive).  A pass:
# no fall and |heading error| at most 30 deg from the switch on -- three times the 10 deg
# that straight.yaml allows a steady run: the switch may cost a heading swing while the
# friction estimate re-adapts, not a lost course.
name: surface_transitions
description: >
  Randomized surface transitions (tile <-> rubber mat, pebbled paving <-> rubber mat) at
  2.5-3.5 rad/s, switch 8-14 s into a 24 s run; pass = no fall and heading error at most
  30 deg after the switch, failure = fall.
base: surface_transition
seed: 11
runs: 120
failure: [fall]
metrics: [peak_roll_deg, heading_error_after_deg, rms_roll_deg, max_abs_turntable_speed]
criteria: {after: surface_switch, max_heading_error_deg: 30.0}
envelope: {x: speed, y: pair}
thesis:
  source: ch 5, robot performance capabilities
  says: driven between tiled floor and 1/4 inch rubber mat and between pebbled paving and
    the same mat at about 3 rad/s, with failure rate of approximately one in eleven
    attempts (counts below taken as 1 of 11)
  runs: 11
  outcomes: {fall: 1}
factors:
  - {name: pair, target: surface.pair,
     choice: [tile->rubber_mat, rubber_mat->tile, pebbled_paving->rubber_mat,
              rubber_mat->pebbled_paving]}
  - {name: t_switch, target: surface.transition_t, uniform: [8.0, 14.0], bins: 3}
  - {name: speed, target: initial.wheel_speed, uniform: [2.5, 3.5], bins: 4}
  - {name: roll0_deg, target: initial.roll_deg, uniform: [-1.5, 1.5], bins: 2}
  - {name: duration, target: duration, value: 24.0}
