"""``make run``: one scenario through the whole graph, recorded, with a verdict.

``python -m unicycle_bringup.run_cli [--scenario NAME|PATH] [--mode lockstep|realtime]``

Starts every node as its own process (:mod:`unicycle_bringup.graph_runner`), records the
run to ``runs/<scenario>-<timestamp>/bag``, reads the bag back with rosbags, and prints
a one-screen summary: scenario, duration, verdict, max and RMS roll, wheel-speed and
heading tracking error, max turntable speed, saturation time, real-time factor (from the
time source's run report, ``<run>/run_report.yaml``).  Writes
``time_histories.png`` and the report page ``report.html`` (verdict, criteria, plots, the
animation, the parameters that differ from the defaults) beside the bag.  Exit status: 0
the verdict is a pass, 1 a fail, 2 a malformed scenario or params file (every node's
parameters are checked before any process starts), 3 the graph stalled or a node died (the
time source included), 130 / 143
interrupted by SIGINT / SIGTERM (the nodes are stopped, the bag is closed, no verdict).

``ROS_DOMAIN_ID``: ``--domain-id``, else ``$ROS_DOMAIN_ID`` when set, else the first free
domain (:func:`unicycle_bringup.graph_runner.pick_domain`: no DDS participant on this host
uses it, no other runner holds it), printed.  The arguments (a given domain in 0-232,
``--pace`` as ``graph.pace``, ``--runs-dir``: :mod:`unicycle_bringup.arguments`) are
checked with the parameters, before a run directory is made.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

EXIT_INTERRUPTED = 128 + signal.SIGINT      # 130 (SIGTERM: 143)


def _end_by_signal(sig: int) -> None:
    """End the process by ``sig`` itself (after a clean stop), as the shell convention
    asks: a parent (make, a shell script) sees an interruption, status 128 + ``sig``."""
    sys.stdout.flush()
    sys.stderr.flush()
    signal.signal(sig, signal.SIG_DFL)
    os.kill(os.getpid(), sig)


try:    # about a second of imports: a Ctrl-C here is an interruption, not a crash
    from unicycle_model.config import ConfigError
    from unicycle_scenario.graph import VIEWER, Graph, build_graph
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.report import RunReport, read_run_report
    from unicycle_scenario.run_params import check_params_files, graph_node_params, new_run_dir
    from unicycle_scenario.spec import Scenario, resolve_scenario

    from .arguments import domain_id, runs_dir, tcp_port
    from .graph_runner import DomainLock, hold_domain, pick_domain, run_graph
    from .param_check import check_run_params
except KeyboardInterrupt:
    print(f'run: interrupted while starting; exit status {EXIT_INTERRUPTED} (interrupted '
          '(SIGINT))', file=sys.stderr)
    _end_by_signal(signal.SIGINT)
    raise       # not reached: SIGINT's default action ends the process
#: the runner's exit statuses (README.md#the-two-commands, "Exit status")
EXIT_MEANING = {0: 'pass', 1: 'fail', 2: 'malformed scenario, params file or argument',
                3: 'graph stalled or a node died', 130: 'interrupted (SIGINT)',
                143: 'interrupted (SIGTERM)'}

__all__ = ['EXIT_MEANING', 'main', 'main_entry', 'describe_exit', 'check_run', 'print_verdict']


def main(argv: list[str] | None = None) -> int:
    """Run the scenario; the exit status of the module docstring."""
    ap = argparse.ArgumentParser(description='Run one scenario through the node graph.')
    ap.add_argument('--scenario', default='default', help='name in config/scenarios or path')
    ap.add_argument('--mode', default='lockstep', choices=('lockstep', 'realtime'))
    ap.add_argument('--runs-dir', default='runs', type=Path)
    ap.add_argument('--pace', type=float, default=None,
                    help='lockstep: step no faster than this multiple of real time (1.0: an '
                         'operator can drive it); default graph.pace (0: flat out)')
    ap.add_argument('--viewer', action='store_true',
                    help='serve the graph live to the Foxglove app (ws://localhost:PORT, '
                         'unicycle_bag.viewer_node), off the step path')
    ap.add_argument('--viewer-port', type=viewer_port, default=None,
                    help='TCP port of the viewer (default viewer.port, 8765)')
    ap.add_argument('--domain-id', type=int, default=None,
                    help='ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID when set, else the first '
                         'free domain on this host)')
    args = ap.parse_args(argv)
    try:
        code = _run(args)
    except KeyboardInterrupt:           # outside the graph run (start-up, analysis)
        code = EXIT_INTERRUPTED
    # make reports any failure as its own status 2: say which one it was
    print(f'run: exit status {code} ({EXIT_MEANING.get(code, "?")})',
          file=sys.stderr if code else sys.stdout)
    return code


def viewer_port(text: str) -> int:
    """``--viewer-port``: an integer in [0, 65535] (0: any free port)."""
    try:
        return tcp_port(text, '--viewer-port')
    except ConfigError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _viewer_port_taken(port: int | None) -> str:
    """Why the viewer could not serve on ``port`` (default ``viewer.port``) of
    ``viewer.host``, ``''`` when it can: checked before anything starts."""
    import socket

    from unicycle_bag.viewer_config import ViewerParams

    params = ViewerParams()
    port = params.port if port is None else port
    with socket.socket() as probe:
        try:
            probe.bind((params.host, port))
        except OSError as err:
            return (f'the viewer cannot serve on {params.host}:{port}: {err.strerror} '
                    '(another viewer or Foxglove bridge? give --viewer-port N, VIEWER_PORT=N)')
    return ''


def describe_exit(code: int | None) -> str:
    """``exit 3``, ``exit 143 (SIGTERM)``, ``killed by SIGKILL`` ... of a process."""
    if code is None:
        return 'still running'
    if code < 0:
        return f'killed by {signal.Signals(-code).name}'
    if code > 128 and code - 128 in signal.Signals._value2member_map_:
        return f'exit {code} ({signal.Signals(code - 128).name})'
    return f'exit {code}'


def check_run(scenario: Scenario, files: list[Path], mode: str, graph: Graph,
              pace: float | None = None) -> None:
    """Every node's parameters for this run -- the params files, the scenario's sections and
    its ``parameters``, ``--pace`` -- checked as the nodes will build them, before anything
    starts (:func:`~unicycle_bringup.param_check.check_run_params`).

    :raises ConfigError: naming the file (or ``--pace``), the node, the key, the value and
        the range
    """
    overrides = [] if pace is None else [('--pace', _pace_params(graph, pace))]
    check_run_params(scenario, files, graph, mode, overrides=overrides)


def _pace_params(graph: Graph, pace: float) -> dict[str, dict[str, object]]:
    return {graph.time_source.name: {'graph': {'pace': float(pace)}}}


def _given_domain(args: argparse.Namespace) -> tuple[int, str] | None:
    """The domain the user gave (``--domain-id``, ``$ROS_DOMAIN_ID``), checked; ``None``:
    none given.

    :raises ConfigError: for a value out of range
    """
    if args.domain_id is not None:
        return domain_id(args.domain_id, '--domain-id'), 'given by --domain-id'
    env = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if env:
        return domain_id(env, '$ROS_DOMAIN_ID'), 'from $ROS_DOMAIN_ID'
    return None


def print_verdict(scenario: Scenario, run_dir: Path, mode: str, real_time_factor: float,
                  report: RunReport | None = None) -> int:
    """The verdict block of a completed run: its bag (``run_dir/bag``) read back, judged,
    plotted (``time_histories.png`` beside it), summarized on stdout, and its report page
    written (``report.html``, :func:`_report_page`).

    :param report: the time source's run report (``None``: read from ``run_dir``)
    :returns: the exit status, 0 a pass, 1 a fail
    """
    from unicycle_analysis.plot import plot_run
    from unicycle_analysis.summary import format_summary, judge_run
    from unicycle_bag.bag_reader import load_run

    run = load_run(run_dir / 'bag')
    metrics, verdict = judge_run(scenario, run)
    png = plot_run(run, run_dir / 'time_histories.png', title=f'{scenario.name} ({mode})')
    summary = format_summary(scenario, metrics, verdict, real_time_factor, run_dir / 'bag', png)
    if report is None:
        report = read_run_report(run_dir)
    print(summary + _report_page(run_dir, run, scenario, metrics, verdict, summary, report,
                                 png))
    return 0 if verdict.passed else 1

def _domain(args: argparse.Namespace) -> tuple[int, str, DomainLock | None]:
    """The run's domain, how it was chosen, and the lock that holds it (a domain another
    run holds: :class:`~unicycle_bringup.graph_runner.DomainBusy`, before anything starts).

    :raises ConfigError: for a given domain out of range
    """
    given = _given_domain(args)
    if given is not None:
        return *given, hold_domain(given[0])
    lock = pick_domain()
    return lock.domain, 'free: no DDS participant on this host, no other run', lock


def _run(args: argparse.Namespace) -> int:
    graph = build_graph(record=True, view=args.viewer)
    try:
        scenario = resolve_scenario(args.scenario)
        files = default_params_files()
        runs_dir(args.runs_dir, '--runs-dir')
        _given_domain(args)
        check_params_files(files, graph)
        check_run(scenario, files, args.mode, graph, args.pace)
    except (ConfigError, FileNotFoundError, ValueError) as err:
        print(f'run: {err}', file=sys.stderr)
        return 2
    if args.viewer:
        refused = _viewer_port_taken(args.viewer_port)
        if refused:
            print(f'run: {refused}', file=sys.stderr)
            return 2
    try:
        domain, how, lock = _domain(args)
    except (ConfigError, RuntimeError) as err:
        print(f'run: ROS_DOMAIN_ID: {err}', file=sys.stderr)
        return 2
    try:
        run_dir = new_run_dir(args.runs_dir, scenario.name)
    except OSError as err:
        if lock is not None:
            lock.release()
        print(f'run: --runs-dir = {str(args.runs_dir)!r}: cannot create a run directory: '
              f'{err.strerror or err}', file=sys.stderr)
        return 2
    print(f'run: scenario {scenario.name!r} ({scenario.duration:g} s, {args.mode}), '
          f'ROS_DOMAIN_ID={domain} ({how}), every node its own process; output {run_dir}',
          flush=True)
    if args.viewer:
        from unicycle_bag.viewer_config import ViewerParams
        port = ViewerParams().port if args.viewer_port is None else args.viewer_port
        print(f'run: live view: Foxglove app -> Open connection -> Foxglove WebSocket -> '
              f'ws://localhost:{port}', flush=True)
    node_params = graph_node_params(scenario, run_dir, mode=args.mode, graph=graph, files=files)
    if args.pace is not None:
        node_params[graph.time_source.name].setdefault('graph', {})['pace'] = float(args.pace)
    if args.viewer and args.viewer_port is not None:
        node_params.setdefault(VIEWER.name, {})['viewer'] = {'port': args.viewer_port}
    try:
        result = run_graph(files, run_dir, node_params, graph=graph,
                           env={'ROS_DOMAIN_ID': str(domain)},
                           timeout=max(120.0, 30.0 * scenario.duration))
    finally:
        if lock is not None:
            lock.release()
    rtf = result.real_time_factor          # from the time source's run report
    if result.interrupted is not None:
        print(f'run: {result.message}; nodes stopped, bag closed: {run_dir / "bag"}',
              file=sys.stderr)
        return 128 + result.interrupted
    if result.plant_exit not in (0, 1) or result.died:
        print(f'run: the graph did not complete: {graph.time_source.name} '
              f'{describe_exit(result.plant_exit)}; {result.message or "see logs"}',
              file=sys.stderr)
        if result.report is not None:
            print(f'run: time source report: {result.report.status}: {result.report.message}',
                  file=sys.stderr)
        print(f'run: logs in {result.logs}', file=sys.stderr)
        for line in (run_dir / 'logs' / 'plant.log').read_text(errors='replace').splitlines()[-5:]:
            print(f'  plant: {line}', file=sys.stderr)
        return 3
    return print_verdict(scenario, run_dir, args.mode, rtf, result.report)


def _report_page(run_dir: Path, run, scenario, metrics, verdict, summary, report, png) -> str:
    """Write ``<run>/report.html`` (:func:`unicycle_analysis.report_page.run_page`); the
    summary's line naming it (a page that cannot be written is said, the verdict stands)."""
    from unicycle_analysis.report_page import REPORT_PAGE, run_page
    try:
        page = run_page(run_dir / REPORT_PAGE, run, scenario, metrics, verdict, summary,
                        report, png, run_dir / 'bag')
    except Exception as err:  # noqa: BLE001 - the run's verdict does not depend on the page
        return f'\nReport        not written: {type(err).__name__}: {err}'
    return f'\nReport        {page}'


def main_entry() -> None:
    """Console script ``run`` and ``python -m``: :func:`main`'s status; interrupted (130,
    143), the process ends by the signal itself after its clean stop, as the shell
    convention asks, so that a parent (make, a shell script) sees an interruption --
    make then stops and exits 130 too instead of 2.  The shell shows 130 / 143."""
    code = main()
    if code in (EXIT_INTERRUPTED, 128 + signal.SIGTERM):
        _end_by_signal(code - 128)
    sys.exit(code)


if __name__ == '__main__':
    main_entry()
