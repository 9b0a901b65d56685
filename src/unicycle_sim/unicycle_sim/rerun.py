"""``rerun <bag> [--set key=value ...] [--graph]``: re-simulate a recorded lockstep run.

Everything comes from the bag (:mod:`unicycle_sim.bag_run`): the params files, the
scenario (timeline, initial condition, surfaces, disturbances, its ``parameters``
section) and its seed.  The cores run in one loop as in the in-process runner
(:func:`unicycle_sim.inprocess.run_inprocess`: the same adapters, the same order, the
same parameter precedence; ``--setpoints recorded`` plays the bag's setpoints -- operator
inputs -- instead of the scenario's timeline), and every step's messages are written, as
the graph's nodes build them (:mod:`unicycle_ros.convert`), into a new bag with the
recorder's topics and QoS, its run metadata record holding the re-run's files (the
scenario with the overrides merged into its ``parameters`` section, so the new bag
re-runs by itself) and ``parent_bag`` / ``parent_created_utc`` / ``overrides`` linking it
to the bag it came from.  ``--graph`` runs the node graph instead (every node its own
process, real DDS, the recorder writing the bag: :func:`record_graph`), from the same
files.  The new bag is then compared with its parent step by step
(:func:`unicycle_analysis.compare.first_divergence`): without overrides the trajectory
must equal the recorded one bit for bit (exit status 1 and the first differing step,
topic and field otherwise); with overrides the first divergence is reported and the
what-if bag is there for ``analyze`` / ``compare``.  Realtime bags are refused (their
steps depend on wall-clock timing).  Exit status 0, 1 (differs without overrides), 2
(the bag cannot be used).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from unicycle_analysis.compare import Divergence, first_divergence
from unicycle_bag.bag_reader import BagReadError
from unicycle_lockstep.step_inputs import setpoint_from_msg
from unicycle_model.config import ConfigError
from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParameterError
from unicycle_model.setpoints import SetpointLimits, validate_setpoint
from unicycle_model.signals import Setpoint
from unicycle_model.timebase import period_ns
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH

from .bag_run import (
    NotOurBagError,
    RecordedRun,
    apply_overrides,
    fill_files,
    missing_hint,
    parse_overrides,
    recorded_run,
)
from .inprocess import run_inprocess
from .recording import BagRecorder

__all__ = ['RerunResult', 'rerun', 'record_inprocess', 'record_graph', 'recorded_setpoints',
           'main']


@dataclass(frozen=True)
class RerunResult:
    """A re-run: its bag, the parent, the first divergence from it (``None``: identical)."""

    bag: Path
    parent: Path
    steps: int
    overrides: Mapping[str, Mapping[str, Any]]
    divergence: Divergence | None
    wall_time: float
    #: why the parent bag was read only to its last whole record (a file cut short: the
    #: comparison stops at its last truth step); empty when it is whole
    parent_problems: tuple[str, ...] = ()


def recorded_setpoints(bag: str | Path, namespace: str = T.NAMESPACE) -> dict[int, Setpoint]:
    """The setpoints recorded in ``bag`` by stamp [ns] (as published, not validated)."""
    from unicycle_bag.bag_reader import read_bag

    topic = T.resolve(T.SETPOINT, namespace)
    out = {}
    for _, msg in read_bag(bag, [topic]).messages.get(topic, []):
        stamp = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
        out[stamp] = setpoint_from_msg(msg)
    return out


class _RecordedCommander:
    """The commander of a re-run that plays the recorded setpoints (operator inputs) at
    their stamps, the scenario's timeline where the bag has none; validated as the
    in-process commander validates the timeline."""

    def __init__(self, params: Any, scenario: Any, recorded: Mapping[int, Setpoint]) -> None:
        self.timeline = scenario.timeline
        self.recorded = recorded
        self.limits = params('lateral_controller', SetpointLimits, 'setpoint_limits')
        self.setpoint = Setpoint(self.limits.rest_wheel_speed, 0.0)

    def step(self, values: Mapping[str, Any]) -> dict[str, Any]:
        stamp = values[T.CLOCK]
        got = self.recorded.get(stamp)
        raw = got if got is not None else self.timeline.at(stamp * 1e-9)
        self.setpoint, _ = validate_setpoint(raw, self.limits, self.setpoint)
        return {T.SETPOINT: self.setpoint}


def record_inprocess(run: RecordedRun, out_bag: str | Path,
                     run_info: Mapping[str, str] | None = None,
                     setpoints: Mapping[int, Setpoint] | None = None) -> int:
    """Simulate ``run`` in process and record every step's messages to ``out_bag``.

    The loop is :func:`unicycle_sim.inprocess.run_inprocess`'s (the plant's raw
    measurement is what goes into the ``imu`` message, as the plant node publishes it; the
    cores get it through the quaternion, as over the graph), ending at the scenario's
    duration or at a fall, as the plant node does; the bag is
    :class:`unicycle_sim.recording.BagRecorder`'s.

    :param setpoints: setpoints by stamp to play instead of the scenario's timeline (a
        run driven by an operator: :func:`recorded_setpoints`)
    :returns: the number of steps recorded
    """
    scenario = run.scenario
    timeline = scenario.timeline

    def published(stamp: int) -> Setpoint:
        got = setpoints.get(stamp) if setpoints is not None else None
        return got if got is not None else timeline.at(stamp * 1e-9)

    adapters = None if setpoints is None else {
        DEFAULT_GRAPH.commander.name:
            lambda params, scen: _RecordedCommander(params, scen, setpoints)}
    info = {'scenario': scenario.name, 'seed': str(scenario.seed), 'mode': 'lockstep',
            'runner': 'rerun (in process)', **(run_info or {})}
    with BagRecorder(out_bag, [*run.files, run.scenario_file], info, published) as rec:
        run_inprocess(list(run.files), scenario, adapters=adapters, observer=rec)
    return rec.steps


def record_graph(run: RecordedRun, run_dir: str | Path, run_info: Mapping[str, str],
                 domain: int | None = None) -> Path:
    """Run ``run`` through the node graph (every node its own process, as ``make run``)
    into ``run_dir`` (its bag: ``run_dir/bag``), the recorder's run metadata carrying
    ``run_info`` too.

    :param domain: ``ROS_DOMAIN_ID`` (default: the environment's)
    :raises RuntimeError: when the graph does not complete
    """
    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.run_params import graph_node_params

    run_dir = Path(run_dir)
    graph = build_graph(record=True)
    params = graph_node_params(run.scenario, run_dir, mode='lockstep', graph=graph,
                               files=list(run.files))
    info = params['recorder']['recorder']['run_info']
    info += [f'{k}={v}' for k, v in run_info.items()] + ['runner=rerun (graph)']
    env = {'ROS_DOMAIN_ID': str(domain)} if domain is not None else None
    result = run_graph(list(run.files), run_dir, params, graph=graph, env=env,
                       timeout=max(120.0, 30.0 * run.scenario.duration))
    if result.plant_exit not in (0, 1) or result.died:
        raise RuntimeError(f'rerun --graph: the graph did not complete (plant exit '
                           f'{result.plant_exit}; {result.message or "see"} {result.logs})')
    return run_dir / 'bag'


def _truth_stamps(bag: Path) -> list[int]:
    from unicycle_bag.bag_reader import read_raw
    return [t for _, t, _ in read_raw(bag, [T.resolve(T.TRUTH)]).messages]


def _recorded_length(run: RecordedRun, bag: Path) -> RecordedRun:
    """``run`` cut to the parent's recorded length: a run can end before its scenario's
    duration (an operator's Ctrl-C in a teleop session, ``run.duration`` set by the runner
    or a test); the re-run stops at the parent's last step (its last ``truth`` stamp)."""
    robot = run.params('plant', RobotParams, 'robot')
    period = period_ns(robot.sensors.sample_rate)
    stamps = _truth_stamps(bag)
    if not stamps:
        return run
    last_k = round(max(stamps) / period)
    if last_k >= math.ceil(run.scenario.duration * 1e9 / period):
        return run
    # end_k = ceil(duration / T) = last_k (half a period below, safe from rounding)
    cut = dataclasses.replace(run.scenario, duration=(last_k - 0.5) * period * 1e-9)
    return dataclasses.replace(run, scenario=cut)


def rerun(bag: str | Path, overrides: Sequence[str] = (), out: str | Path | None = None,
          graph: bool = False, domain: int | None = None,
          setpoints: str = 'scenario', fill_from: Sequence[str | Path] = ()) -> RerunResult:
    """Re-run the lockstep run of ``bag`` (with ``overrides``) into a new bag.

    :param out: the new bag directory (default: ``<bag>_rerun-<YYYYmmdd-HHMMSS>`` beside
        the bag); with ``graph``, the run directory (the bag is ``out/bag``)
    :param graph: through the node graph instead of in process
    :param domain: ``ROS_DOMAIN_ID`` of the graph
    :param setpoints: ``scenario`` (the scenario's timeline, as the scenario commander
        played it) or ``recorded`` (the bag's setpoints at their stamps: operator inputs;
        in process only)
    :param fill_from: params files for parameters the bag's files lack
        (:func:`~unicycle_sim.bag_run.recorded_run`)
    :raises NotOurBagError: for a foreign bag (no run metadata) or a realtime run
    :raises RuntimeError: when the graph does not complete
    """
    bag = Path(bag)
    run = recorded_run(bag, feature='rerun', fill_from=fill_from)
    if run.mode != 'lockstep':
        raise NotOurBagError(f'{bag}: rerun needs a lockstep run (this bag is mode='
                             f'{run.mode}: its steps depended on wall-clock timing)')
    over = parse_overrides(overrides, run.files) if overrides else {}
    run = apply_overrides(run, over)
    run = _recorded_length(run, bag)
    out = Path(out) if out is not None else \
        bag.with_name(f'{bag.name}_rerun-{time.strftime("%Y%m%d-%H%M%S")}')
    start = time.perf_counter()
    info = {'parent_bag': str(bag.resolve()),
            'parent_created_utc': run.info.get('created_utc', ''),
            'overrides': '; '.join(f'{n}:{k}={v}' for n, p in over.items()
                                   for k, v in p.items())}
    if setpoints not in ('scenario', 'recorded'):
        raise ValueError(f'rerun: setpoints {setpoints!r}; allowed: scenario, recorded')
    if graph and setpoints == 'recorded':
        raise ValueError('rerun: --setpoints recorded runs in process only (the graph\'s '
                         'commander plays the scenario)')
    if graph:
        new_bag = record_graph(run, out, info, domain)
        from unicycle_bag.bag_reader import read_raw
        steps = sum(1 for t, _, _ in read_raw(new_bag, [T.resolve(T.TRUTH)]).messages)
    else:
        new_bag = out
        info['setpoints'] = setpoints
        steps = record_inprocess(run, out, info, recorded_setpoints(bag)
                                 if setpoints == 'recorded' else None)
    wall = time.perf_counter() - start
    from unicycle_bag.bag_reader import read_raw
    problems = read_raw(bag, [T.resolve(T.TRUTH)]).problems
    # a parent cut short lost the tail of its last step (its truth, published first, may
    # be there without the step's later topics): compare its whole steps, the one before
    until = max(_truth_stamps(bag)) - period_ns(
        run.params('plant', RobotParams, 'robot').sensors.sample_rate) if problems else None
    return RerunResult(new_bag, bag, steps, over, first_divergence(bag, new_bag,
                                                                   until_ns=until),
                       wall, problems)


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``rerun``."""
    ap = argparse.ArgumentParser(prog='rerun', description=__doc__.split('\n')[0])
    ap.add_argument('bag', type=Path)
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='parameter override (repeatable), e.g. friction.method=none')
    ap.add_argument('--out', type=Path, help='the new bag directory (--graph: run directory)')
    ap.add_argument('--graph', action='store_true',
                    help='through the node graph (every node its own process, real DDS)')
    ap.add_argument('--domain-id', type=int, help='ROS_DOMAIN_ID of the graph')
    ap.add_argument('--setpoints', choices=('scenario', 'recorded'), default='scenario',
                    help='the scenario\'s timeline, or the recorded setpoints (a run '
                         'driven by an operator)')
    ap.add_argument('--fill-missing', nargs='?', const='config', metavar='DIR',
                    help='params the bag\'s files lack (a bag older than the code) from the '
                         'params files of DIR (default: the current config/)')
    args = ap.parse_args(None if argv is None else list(argv))
    try:
        res = rerun(args.bag, args.set, args.out, args.graph, args.domain_id, args.setpoints,
                    fill_files(args.fill_missing))
    except (BagReadError, ConfigError, ParameterError, ValueError, RuntimeError) as err:
        print(f'rerun: {err}{missing_hint(err)}', file=sys.stderr)
        return 2
    over = ', '.join(f'{n}:{k}={v}' for n, p in res.overrides.items() for k, v in p.items())
    print(f'rerun of {res.parent}: {res.steps} steps in {res.wall_time:.1f} s, overrides: '
          f'{over or "none"}\nbag   {res.bag}')
    for problem in res.parent_problems:
        print(f'note  the parent bag: {problem}; compared up to its last truth step')
    if res.divergence is None:
        print('trajectory bit-identical to the parent bag (every simulated topic)')
        return 0
    print(f'diverges from the parent: {res.divergence}')
    return 0 if res.overrides else 1


if __name__ == '__main__':
    sys.exit(main())
