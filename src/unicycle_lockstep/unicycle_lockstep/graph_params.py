"""Graph-wide node parameters (``graph.*``): time mode, lockstep watchdogs, executor."""

from __future__ import annotations

from dataclasses import dataclass

from unicycle_model.paramset import ParameterError, ParamSet, param
from unicycle_scenario.run_params import RUN_ID_MAX

__all__ = ['GraphParams']


@dataclass(frozen=True)
class GraphParams(ParamSet):
    """How a node takes part in the graph (docs/design.md, lockstep time)."""

    mode: str = param('', doc='lockstep: plant owns simulated time; realtime: wall-clock 18.2 Hz',
                      source='deterministic simulated time (docs/design.md)',
                      choices=('lockstep', 'realtime'))
    resend_after: float = param('s (wall)', 0.01, 60.0,
                                doc='lockstep: re-publish the current step after this long '
                                    'without progress (covers start-up discovery races)',
                                source='design choice')
    stall_timeout: float = param('s (wall)', 0.1, 600.0,
                                 doc='lockstep: report the stalled participants and stop after '
                                     'this long without progress', source='design choice')
    command_timeout_periods: int = param('periods', 1, 1000,
                                         doc='realtime: commands older than this are stale '
                                             '(graph.command_loss applies)',
                                         source='realtime: stale commands never applied')
    command_grace_periods: int = param('periods', 0, 1000,
                                       doc='realtime: after a command went stale, apply '
                                           'graph.command_loss this long, then report the '
                                           'robot uncontrolled', source='design choice '
                                           '(docs/design.md#time: the robot falls about 1.2 s '
                                           'after losing the wheel command)')
    command_loss: str = param('', doc='realtime: torque applied while a command is stale: '
                                      'zero, hold (the last command) or decay',
                              source='measured: test/test_command_loss.py (docs/design.md#time)',
                              choices=('zero', 'hold', 'decay'))
    dead_after: float = param('s (wall)', 0.1, 600.0,
                              doc='realtime: a participant gone from the graph, or a command '
                                  'input silent this long, ends the run (exit status 3)',
                              source='liveness: a dead participant named within 2 s')
    executor: str = param('', doc='rclpy executor', source='benchmarked (make bench)',
                          choices=('events', 'single_threaded'))
    pace: float = param('x real time', 0.0, 100.0,
                        doc='lockstep: step no faster than this multiple of real time '
                            '(1.0 = real time, so an operator can drive a deterministic, '
                            'recorded run); 0 = as fast as the graph computes',
                        source='operator driving (a deterministic run at human speed)',
                        default=0.0)
    run_id: int = param('', 0, RUN_ID_MAX,
                        doc='the run\'s id, stamped into every message of ours the lockstep '
                            'moves (run_id field); a message of another run is refused, '
                            'reported. 0: no run (a node started alone): nothing checked',
                        source='run id: another run\'s messages refused '
                               '(unicycle_scenario.run_params.new_run_id)',
                        default=0)
    rt_priority: int = param('', 0, 99,
                             doc='SCHED_FIFO priority of every thread of the node (1-99); 0 = '
                                 'off, the normal scheduler.  Needs CAP_SYS_NICE or an rtprio '
                                 'limit; refused: a warning, the node runs on',
                             source='realtime jitter (unicycle_lockstep.rt_settings, '
                                    'docs/performance.md#realtime-mode)', default=0)
    cpu_affinity: str = param('', doc='CPUs the node runs on, a Linux CPU list ("1", "0,2-3"); '
                                      'empty = off, every CPU.  Refused: a warning, the node '
                                      'runs on',
                              source='realtime jitter (unicycle_lockstep.rt_settings, '
                                     'docs/design.md#time)', default='')

    def validate(self) -> None:
        from .rt_settings import parse_cpu_list
        try:
            parse_cpu_list(self.cpu_affinity)
        except ValueError as err:
            raise ParameterError(str(err)) from None
