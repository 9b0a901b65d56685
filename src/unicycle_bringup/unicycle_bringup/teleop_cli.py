"""``make teleop``: drive the robot from this terminal while the recorded graph runs behind.

``python -m unicycle_bringup.teleop_cli [--scenario teleop] [--mode realtime|lockstep]
[--runs-dir runs]``

Starts the whole graph (:mod:`unicycle_bringup.run_cli`, its own process group, output in
``<runs>/teleop-runner-<pid>.log``) in realtime mode, or in lockstep paced at real time
(``graph.pace: 1.0``: deterministic and fully recorded, so the session can be re-run from
its bag), on one ROS domain (``$ROS_DOMAIN_ID``, else a free one, held for the session)
with the graph's DDS profile and the live viewer (``--no-viewer``: without; the Foxglove
app connects to ``ws://localhost:8765``), waits until it steps, then runs the ``teleop_keyboard``
driver in the foreground on this terminal.  When the driver quits
(``q``, Ctrl-C) the graph is stopped with SIGINT (the bag is closed) and the bag's path
and the runner's status are printed.  Exit status: ``q`` is the normal end of a session,
0 (the runner, stopped by it, says "interrupted"); otherwise the runner's (0 pass, 1 fail
when the run ended by itself first, 3 died, 130 interrupted by Ctrl-C or a signal), 2
when the scenario or params are bad or stdin is not a terminal.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from unicycle_model.config import ConfigError
from unicycle_scenario.locate import config_dir, dds_environment
from unicycle_scenario.report import read_run_report

from .arguments import domain_id
from .graph_runner import DOMAIN_HANDED_DOWN_ENV, pick_domain
from .run_cli import describe_exit

__all__ = ['main', 'session_status']

#: how long the graph may take to start stepping [s wall]
START_TIMEOUT = 120.0


def _newest_run(runs_dir: Path, name: str, after: float) -> Path | None:
    runs = [p for p in runs_dir.glob(f'{name}-*') if p.is_dir() and p.stat().st_mtime >= after]
    return max(runs, key=lambda p: p.stat().st_mtime) if runs else None


def main(argv: list[str] | None = None) -> int:
    """Run a teleop session; returns the exit status."""
    ap = argparse.ArgumentParser(description='Drive the robot live from the keyboard.')
    ap.add_argument('--scenario', default='teleop', help='name in config/scenarios or path')
    ap.add_argument('--mode', default='realtime', choices=('realtime', 'lockstep'),
                    help='lockstep is paced at real time (graph.pace 1.0)')
    ap.add_argument('--runs-dir', default='runs', type=Path)
    ap.add_argument('--no-viewer', action='store_true',
                    help='no live viewer (default: on, ws://localhost:8765)')
    ap.add_argument('--viewer-port', default=None, help='TCP port of the live viewer')
    args = ap.parse_args(argv)
    if not os.isatty(sys.stdin.fileno()):
        print('teleop: needs a terminal (stdin is not a tty)', file=sys.stderr)
        return 2
    env_domain = os.environ.get('ROS_DOMAIN_ID', '').strip()
    try:
        given = domain_id(env_domain, '$ROS_DOMAIN_ID') if env_domain else None
    except ConfigError as err:
        print(f'teleop: {err}', file=sys.stderr)
        return 2
    args.runs_dir.mkdir(parents=True, exist_ok=True)
    log_path = args.runs_dir / f'teleop-runner-{os.getpid()}.log'
    lock = None if given is not None else pick_domain()
    domain = given if given is not None else lock.domain  # type: ignore[union-attr]
    env = {**os.environ, **dds_environment(), 'ROS_DOMAIN_ID': str(domain),
           # the runner runs in the domain this session picked and holds
           **({DOMAIN_HANDED_DOWN_ENV: str(domain)} if lock is not None else {})}
    started = time.time() - 1.0
    quit_by_operator = False
    cmd = [sys.executable, '-m', 'unicycle_bringup.run_cli', '--scenario', args.scenario,
           '--mode', args.mode, '--runs-dir', str(args.runs_dir), '--domain-id', str(domain)]
    if args.mode == 'lockstep':
        cmd += ['--pace', '1.0']
    if not args.no_viewer:
        cmd += ['--viewer', *(['--viewer-port', args.viewer_port] if args.viewer_port else [])]
    with open(log_path, 'wb') as log:
        runner = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log,
                                  stderr=subprocess.STDOUT, start_new_session=True, env=env)
    try:
        print(f'teleop: starting the graph ({args.mode}, scenario {args.scenario}, '
              f'ROS_DOMAIN_ID={domain}); runner log {log_path}', flush=True)
        name = Path(args.scenario).stem
        deadline = time.monotonic() + START_TIMEOUT
        run_dir = None
        while time.monotonic() < deadline and runner.poll() is None:
            run_dir = run_dir or _newest_run(args.runs_dir, name, started)
            report = read_run_report(run_dir) if run_dir is not None else None
            if report is not None and report.status != 'starting':
                break
            time.sleep(0.2)
        else:
            code = runner.poll()
            print(f'teleop: the graph did not start (runner exit {code}); see {log_path}',
                  file=sys.stderr)
            return code if code else 3
        cfg = config_dir()
        keyboard = subprocess.run(
            [sys.executable, '-m', 'unicycle_teleop.teleop_keyboard_node', '--ros-args',
             '-p', 'use_sim_time:=false', '--params-file', str(cfg / 'graph.yaml'),
             '--params-file', str(cfg / 'teleop.yaml')], check=False, env=env)
        if keyboard.returncode != 0:
            print(f'teleop: keyboard driver exit {keyboard.returncode}', file=sys.stderr)
        quit_by_operator = keyboard.returncode == 0 and runner.poll() is None
    except KeyboardInterrupt:
        pass
    finally:
        if runner.poll() is None:
            os.killpg(runner.pid, signal.SIGINT)
        try:
            code = runner.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(runner.pid, signal.SIGKILL)
            code = runner.wait()
        if lock is not None:
            lock.release()
    print(log_path.read_text(errors='replace').rstrip()[-3000:])
    status = session_status(code, quit_by_operator)
    print(f'teleop: runner {describe_exit(code)}; bag under {run_dir}'
          + ('; session ended by the operator (q)' if quit_by_operator else ''), flush=True)
    return status


def session_status(runner: int, quit_by_operator: bool) -> int:
    """The session's exit status from the runner's return code (negative: killed by that
    signal) and how the session ended: the operator's ``q`` is the normal end (0), though
    the runner, stopped by it with SIGINT, says interrupted (130); otherwise the runner's
    status, a signal as the shell shows it (``128 + n``)."""
    code = 128 - runner if runner < 0 else runner
    if quit_by_operator and code == 128 + signal.SIGINT:
        return 0
    return code


if __name__ == '__main__':
    sys.exit(main())
