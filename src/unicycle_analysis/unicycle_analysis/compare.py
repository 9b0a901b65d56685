"""``compare <bag> <bag> [...]``: runs side by side -- metrics, time histories, divergence.

* the metrics table (:class:`~unicycle_analysis.metrics.RunMetrics`) of every bag in one
  column each, with the difference to the first bag;
* the time histories of ``time_histories.png`` (:func:`unicycle_analysis.plot.plot_runs`),
  every run overlaid;
* for each bag after the first, the first step where it and the first bag differ
  (:func:`first_divergence`): the stamp, the topic and the field (bit-for-bit comparison
  of every field of the deserialized messages of the simulated topics, aligned by
  stamp; the ``run_id`` field, a run's identity and not its content, is left out) --
  meaningful for lockstep runs, whose steps share the stamp grid; for realtime
  runs it reports that their stamps differ.

Bags without our run metadata record compare too (metrics without the scenario's
settling windows); bags without our topics compare on the topics they share (first
divergence only).  No ROS dependency.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from unicycle_bag.bag_reader import BagReadError, load_run, read_bag, read_raw, scenario_from_bag
from unicycle_bag.run_series import RunSeries
from unicycle_model.config import ConfigError
from unicycle_scenario import topics as T

from .messages import flatten, same_value
from .metrics import RunMetrics, compute_metrics
from .plot import plot_runs

__all__ = ['SIMULATED_TOPICS', 'Divergence', 'first_divergence', 'run_metrics', 'metrics_table',
           'main']

#: Topics whose payloads are a function of the scenario and seed alone (data-flow order:
#: a divergence at one stamp is reported on the first of these that differs).
SIMULATED_TOPICS = (T.CLOCK, T.TRUTH, T.IMU, T.JOINT_STATES, T.SETPOINT, T.LATERAL_TORQUE_GS,
                    T.WHEEL_TORQUE_CMD, T.FRICTION_STATE, T.TURNTABLE_TORQUE_CMD)
_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class Divergence:
    """The first difference between two runs.

    :param step: index of the step (position in the first bag's stamps of ``topic``)
    :param stamp_ns: its stamp [ns]
    :param topic: the topic
    :param field: the flattened field (``'<missing>'``: one bag lacks the message)
    :param a: the value in the first bag
    :param b: the value in the second bag
    """

    step: int
    stamp_ns: int
    topic: str
    field: str
    a: Any
    b: Any

    def __str__(self) -> str:
        return (f'step {self.step} (t = {self.stamp_ns * 1e-9:.6f} s), {self.topic} '
                f'{self.field}: {self.a!r} vs {self.b!r}')


def _stamp_of(msg: Any, log_ns: int) -> int:
    header = getattr(msg, 'header', None)
    stamp = getattr(header, 'stamp', None) or getattr(msg, 'clock', None)
    if stamp is None:
        return log_ns
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def first_divergence(bag_a: str | Path, bag_b: str | Path,
                     topics: Sequence[str] = SIMULATED_TOPICS,
                     namespace: str = T.NAMESPACE) -> Divergence | None:
    """The earliest stamp at which a message of ``topics`` differs between the bags
    (``None``: every message identical, bit for bit, field by field).

    A stamp present in one bag and not in the other is a difference (field
    ``'<missing>'``; ``'<ended>'`` past the end of the shorter run).
    """
    names = [T.resolve(t, namespace) for t in topics]
    a = read_bag(bag_a, names).messages
    b = read_bag(bag_b, names).messages
    best: Divergence | None = None
    for topic in names:
        ma = {_stamp_of(m, s): m for s, m in a.get(topic, [])}
        mb = {_stamp_of(m, s): m for s, m in b.get(topic, [])}
        if not ma and not mb:
            continue
        end = min(max(ma, default=-1), max(mb, default=-1))
        for i, stamp in enumerate(sorted(set(ma) | set(mb))):
            if best is not None and stamp >= best.stamp_ns:
                break
            if stamp not in ma or stamp not in mb:
                best = Divergence(i, stamp, topic, '<ended>' if stamp > end else '<missing>',
                                  stamp in ma, stamp in mb)
                break
            fa = [kv for kv in flatten(ma[stamp]) if kv[0] != 'run_id']
            fb = [kv for kv in flatten(mb[stamp]) if kv[0] != 'run_id']
            diff = _first_field_difference(fa, fb)
            if diff is not None:
                best = Divergence(i, stamp, topic, *diff)
                break
    return best


def _first_field_difference(fa: list[tuple[str, Any]], fb: list[tuple[str, Any]]
                            ) -> tuple[str, Any, Any] | None:
    if [k for k, _ in fa] != [k for k, _ in fb]:
        ka, kb = dict(fa), dict(fb)
        key = next(k for k in [*ka, *kb] if k not in ka or k not in kb)
        return key, ka.get(key), kb.get(key)
    for (k, va), (_, vb) in zip(fa, fb):
        if not same_value(va, vb):
            return k, va, vb
    return None


#: rows of the metrics table: (label, RunMetrics field, scale, unit)
_ROWS: tuple[tuple[str, str, float, str], ...] = (
    ('steps', 'steps', 1.0, ''), ('duration', 'duration', 1.0, 's'),
    ('fell', 'fell', 1.0, ''), ('max |roll|', 'max_abs_roll', _DEG, 'deg'),
    ('RMS roll', 'rms_roll', _DEG, 'deg'), ('max |pitch|', 'max_abs_pitch', _DEG, 'deg'),
    ('wheel speed err RMS', 'wheel_speed_error_rms', 1.0, 'rad/s'),
    ('wheel speed err max', 'wheel_speed_error_max', 1.0, 'rad/s'),
    ('heading err RMS', 'heading_error_rms', _DEG, 'deg'),
    ('heading err max', 'heading_error_max', _DEG, 'deg'),
    ('max |turntable speed|', 'max_abs_turntable_speed', 1.0, 'rad/s'),
    ('pitch motor saturated', 'wheel_saturation_time', 1.0, 's'),
    ('yaw motor saturated', 'turntable_saturation_time', 1.0, 's'),
    ('turntable over-speed', 'turntable_overspeed_time', 1.0, 's'),
    ('tachometer A/D at limit', 'adc_saturation_time', 1.0, 's'),
)
assert {f for _, f, _, _ in _ROWS} <= {f.name for f in fields(RunMetrics)}


def run_metrics(run: RunSeries, source: str = '<run>') -> RunMetrics:
    """The metrics of a recorded run, judged on its scenario's settling windows when the
    bag carries its scenario (our run metadata), else on every sample.

    :param source: the bag's name, for the messages
    """
    try:
        scenario = scenario_from_bag(run, source)
    except ConfigError:
        scenario = None
    if scenario is None:
        return compute_metrics(run)
    st = scenario.criteria.settling_time
    return compute_metrics(run, st, scenario.timeline.unsettled_intervals(st, scenario.duration))


def _fmt(v: float) -> str:
    return f'{v:12.4g}' if math.isfinite(v) else f'{"n/a":>12s}'


def metrics_table(labels: Sequence[str], metrics: Sequence[RunMetrics]) -> str:
    """The metrics of each run in a column, each later run followed by its difference to
    the first (Δ)."""
    head = f'{"":26s}{"":6s}' + ''.join(
        f'{lab[-12:]:>12s}' + (f'{"Δ":>12s}' if i else '') for i, lab in enumerate(labels))
    rows = [head]
    for label, name, scale, unit in _ROWS:
        vals = [float(getattr(m, name)) * scale for m in metrics]
        cells = _fmt(vals[0]) + ''.join(_fmt(v) + _fmt(v - vals[0]) for v in vals[1:])
        rows.append(f'{label:26s}{unit:6s}{cells}')
    return '\n'.join(rows)


def compare(bags: Sequence[str | Path], png: str | Path | None = None,
            namespace: str = T.NAMESPACE) -> str:
    """The comparison text of ``bags`` (and the overlaid plot in ``png``).

    :raises BagReadError: when a bag cannot be read
    """
    runs: list[RunSeries] = []
    metrics: list[RunMetrics] = []
    notes: list[str] = []
    for bag in bags:
        try:
            run = load_run(bag, namespace)
        except BagReadError as err:
            if not Path(bag).exists():
                raise
            notes.append(f'no metrics or time histories: {err}')
            runs, metrics = [], []
            break
        runs.append(run)
        metrics.append(run_metrics(run, str(bag)))
    labels = [Path(b).parent.name if Path(b).name == 'bag' else Path(b).name for b in bags]
    out = ['runs:'] + [f'  [{i}] {b}' for i, b in enumerate(bags)]
    if metrics:
        out += ['', metrics_table([f'[{i}]' for i in range(len(bags))], metrics), '']
    out += notes
    ours = bool(metrics)
    for i, bag in enumerate(bags[1:], start=1):
        topics: Sequence[str] = SIMULATED_TOPICS
        if not ours:      # not our graph's bags: every topic the two have in common
            topics = sorted(set(read_raw(bags[0]).topics) & set(read_raw(bag).topics))
        div = first_divergence(bags[0], bag, topics, namespace=namespace)
        what = 'every simulated topic' if ours else f'{len(topics)} common topics'
        out.append(f'[0] vs [{i}]: ' + (f'identical on {what}' if div is None
                                         else f'first divergence at {div}'))
    for i, run in enumerate(runs):
        out += [f'[{i}] warning: {w}' for w in run.warnings]
    if png is not None and runs:
        plot_runs(runs, png, labels=labels, title='compare: ' + ' vs '.join(labels))
        out.append(f'plot {png}')
    return '\n'.join(out)


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``compare``."""
    ap = argparse.ArgumentParser(prog='compare', description=__doc__.split('\n')[0])
    ap.add_argument('bags', type=Path, nargs='+', help='two or more bag directories')
    ap.add_argument('--png', type=Path, help='overlaid time histories (default: '
                                             'compare.png beside the first bag)')
    ap.add_argument('--no-png', action='store_true')
    ap.add_argument('--namespace', default=T.NAMESPACE)
    args = ap.parse_args(None if argv is None else list(argv))
    if len(args.bags) < 2:
        ap.error('give at least two bags')
    png = None if args.no_png else (args.png or args.bags[0].parent / 'compare.png')
    try:
        print(compare(args.bags, png, args.namespace))
    except BagReadError as err:
        print(f'compare: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
