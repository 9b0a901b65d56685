"""Graph-wide node parameters (``graph.*``): time mode, lockstep watchdogs, executor."""

from __future__ import annotations

from dataclasses import dataclass

from unicycle_model.paramset import ParamSet, param

__all__ = ['GraphParams']


@dataclass(frozen=True)
class GraphParams(ParamSet):
    """How a node takes part in the graph (DESIGN §3)."""

    mode: str = param('', doc='lockstep: plant owns simulated time; realtime: wall-clock 18.2 Hz',
                      source='DESIGN §3', choices=('lockstep', 'realtime'))
    resend_after: float = param('s (wall)', 0.01, 60.0,
                                doc='lockstep: re-publish the current step after this long '
                                    'without progress (covers start-up discovery races)',
                                source='design choice')
    stall_timeout: float = param('s (wall)', 0.1, 600.0,
                                 doc='lockstep: report the stalled participants and stop after '
                                     'this long without progress', source='design choice')
    command_timeout_periods: int = param('periods', 1, 1000,
                                         doc='realtime: commands older than this are lost and '
                                             'the plant holds zero torque', source='DESIGN §3, §8')
    null: bool = param('', doc='null graph: same processes, topics, messages and waits, but no '
                                 'computation (benchmark of the messaging ceiling)',
                       source='make bench')
    executor: str = param('', doc='rclpy executor', source='benchmarked (make bench)',
                          choices=('events', 'single_threaded'))
