"""Which loss policy keeps the robot up longest when a torque command goes silent
in realtime: measured on the plant core with the in-process graph (``default``,
loss of the wheel command at 6 s, two seeds).  The graph's default
(``graph.command_loss`` in config/graph.yaml) must be the measured best.

Measured (seeds 1-5, loss at 6 s and 13 s; docs/design.md#time): time up after losing the
wheel command -- zero 1.23 s mean (1.15-1.37), hold 1.45 s (1.26-1.70), decay with
4 periods 1.43 s (1.15-2.03); losing only the turntable command the robot stayed up the
whole 10 s horizon with every policy.
"""

import statistics

from command_loss_sim import time_up_after_loss
from unicycle_model.config import node_parameters

from graph_helpers import CONFIG


def test_hold_last_keeps_the_robot_up_longer_than_zero_or_decay_and_is_the_default():
    up = {p: statistics.mean(time_up_after_loss(p, ('wheel',), seed=s) for s in (1, 2))
          for p in ('zero', 'hold', 'decay')}
    assert up['hold'] > up['zero'] + 0.2, up
    assert up['hold'] > up['decay'], up
    assert all(u < 3.0 for u in up.values()), up    # none saves it: report it uncontrolled
    params = node_parameters([CONFIG / 'graph.yaml'], '/unicycle/plant')
    assert params['graph.command_loss'] == 'hold'
