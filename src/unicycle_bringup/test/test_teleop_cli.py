"""``make teleop``'s exit status: ``q`` is the normal end of a session."""

import signal

from unicycle_bringup.teleop_cli import session_status


def test_q_is_a_normal_end_though_the_stopped_runner_says_interrupted():
    # the runner ends by the SIGINT it was stopped with: -2 (the shell shows 130)
    assert session_status(-signal.SIGINT, quit_by_operator=True) == 0
    assert session_status(130, quit_by_operator=True) == 0


def test_otherwise_the_runner_s_status():
    assert session_status(-signal.SIGINT, quit_by_operator=False) == 130     # Ctrl-C
    assert session_status(3, quit_by_operator=True) == 3       # died before the stop
    assert session_status(1, quit_by_operator=False) == 1      # the run ended by itself
    assert session_status(-signal.SIGTERM, quit_by_operator=True) == 143
