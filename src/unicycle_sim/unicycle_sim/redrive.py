"""``redrive <bag> --node NODE [--set key=value ...]``: open-loop re-drive of one core.

Feeds the recorded inputs of every step to the pure core of ``lateral_controller``,
``longitudinal_controller`` or ``friction_compensator`` -- built by the in-process
runner's adapter (:data:`unicycle_sim.inprocess.ADAPTERS`) with the parameters the
node had (the bag's params files and scenario, :mod:`unicycle_sim.bag_run`) or with
overrides -- and compares its outputs with the commands the node published:

* inputs: ``imu`` + ``joint_states`` (and ``setpoint`` for the controllers,
  ``lateral/torque_gs`` for the compensator) of each stamp t_k, turned into the core's
  inputs by :class:`unicycle_lockstep.step_inputs.StepInputs`, the conversion the step nodes
  use (non-finite sensors refused and the last good measurement held; setpoints validated
  against ``setpoint_limits`` with the last accepted one held); as in the node, a
  non-finite controller output is not published (the last one is held);
* outputs: ``lateral/torque_gs``, ``wheel/torque_cmd`` or ``turntable/torque_cmd`` and
  ``friction/state`` (torque [N*m, motor shaft], saturation flag, the compensator's
  estimate [N*m], reference yaw rate and tracking error [rad/s], adapted parameters).

With the bag's own parameters the outputs must equal the recorded ones bit for bit (exit
status 1 and the first differing step otherwise): a regression check of a code change
against an old bag.  With ``--set`` overrides the differences are the answer: a table
(``redrive.txt``) and a plot (``redrive.png``) in ``--out``.  Lockstep bags are exact;
in a realtime bag a controller used the newest setpoint it had received, which the bag
does not record: the newest recorded setpoint stamped at or before t_k is used (said in
the result's warnings).  Exit status: 0 identical (or overrides given), 1 different, 2 the
bag cannot be used (foreign bag: refused by name).
"""

from __future__ import annotations

import argparse
import math
import sys
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_analysis.cli import draw_figures
from unicycle_analysis.figures import GAIN_NAMES, figure_names
from unicycle_bag.bag_reader import BagReadError, load_run, read_bag
from unicycle_lockstep.step_inputs import StepInputs
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_model.setpoints import SetpointLimits
from unicycle_scenario import topics as T

from .bag_run import (
    RecordedRun,
    apply_overrides,
    compensator_estimates,
    fill_files,
    missing_hint,
    parse_overrides,
    recorded_run,
)
from .inprocess import ADAPTERS

__all__ = ['NODES', 'Channel', 'RedriveResult', 'redrive', 'redrive_figures', 'plot_redrive',
           'main']

#: node -> (its extra stamped input, its torque topic, takes a setpoint)
NODES: dict[str, tuple[str | None, str, bool]] = {
    'lateral_controller': (None, T.LATERAL_TORQUE_GS, True),
    'longitudinal_controller': (None, T.WHEEL_TORQUE_CMD, True),
    'friction_compensator': (T.LATERAL_TORQUE_GS, T.TURNTABLE_TORQUE_CMD, False),
}
_FRICTION_FLOATS = (('gamma_out', 'N*m'), ('friction_estimate', 'N*m'),
                    ('reference_yaw_rate', 'rad/s'), ('tracking_error', 'rad/s'))


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


@dataclass
class Channel:
    """One output of the core over the run: recorded and re-driven, per step.

    :param name: ``topic.field``
    :param unit: SI unit ('' for flags)
    :param recorded: the bag's values (NaN where the bag lacks the step)
    :param redriven: the core's values
    """

    name: str
    unit: str
    recorded: np.ndarray
    redriven: np.ndarray

    def differs(self) -> np.ndarray:
        """Per step: not bit-identical (NaN equals NaN of the same bits)."""
        a, b = self.recorded, self.redriven
        if a.dtype == object:
            return np.array([x != y for x, y in zip(a, b)], dtype=bool)
        out: np.ndarray = a.astype(np.float64).view(np.int64) != b.astype(np.float64).view(np.int64)
        return out


@dataclass
class RedriveResult:
    """Outcome of one re-drive."""

    node: str
    bag: Path
    stamps_ns: np.ndarray
    channels: list[Channel]
    overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    #: per-step internals of the core (lateral controller: ``gain.<name>`` of
    #: :data:`unicycle_analysis.figures.GAIN_NAMES`, ``omega_rate`` [rad/s^2])
    internals: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        """Time since the first step [s]."""
        return (self.stamps_ns - self.stamps_ns[0]) * 1e-9 if len(self.stamps_ns) else \
            np.zeros(0)

    def identical(self) -> bool:
        """Every output of every step bit-identical to the recorded one."""
        return not any(c.differs().any() for c in self.channels)

    def first_difference(self) -> tuple[int, str] | None:
        """``(step index, channel)`` of the first differing output; ``None``: none."""
        best: tuple[int, str] | None = None
        for c in self.channels:
            d = np.flatnonzero(c.differs())
            if len(d) and (best is None or d[0] < best[0]):
                best = (int(d[0]), c.name)
        return best

    def table(self) -> str:
        """Per channel: steps that differ, first one, max and RMS |re-driven - recorded|."""
        rows = [f'redrive {self.node} on {self.bag} ({len(self.stamps_ns)} steps)',
                'overrides: ' + (', '.join(f'{n}:{k}={v}' for n, p in self.overrides.items()
                                           for k, v in p.items()) or 'none (the bag parameters)'),
                f'{"output":44s} {"unit":6s} {"differ":>7s} {"first [s]":>9s} '
                f'{"max|d|":>11s} {"rms d":>11s} {"rms rec":>11s}']
        for c in self.channels:
            d = c.differs()
            first = f'{self.t[np.argmax(d)]:9.3f}' if d.any() else f'{"-":>9s}'
            if c.recorded.dtype == object:
                rows.append(f'{c.name:44s} {c.unit:6s} {int(d.sum()):7d} {first}')
                continue
            diff = c.redriven.astype(float) - c.recorded.astype(float)
            ok = np.isfinite(diff)
            mx = float(np.max(np.abs(diff[ok]))) if ok.any() else math.nan
            rms = float(np.sqrt(np.mean(diff[ok] ** 2))) if ok.any() else math.nan
            rec = c.recorded.astype(float)
            rr = float(np.sqrt(np.nanmean(rec ** 2))) if np.isfinite(rec).any() else math.nan
            rows.append(f'{c.name:44s} {c.unit:6s} {int(d.sum()):7d} {first} '
                        f'{mx:11.4g} {rms:11.4g} {rr:11.4g}')
        where = self.first_difference()
        rows.append('bit-identical to the recorded outputs' if where is None else
                    f'first difference: step {where[0]} (t = {self.t[where[0]]:.3f} s), '
                    f'{where[1]}')
        rows += [f'warning: {w}' for w in self.warnings]
        return '\n'.join(rows)


def redrive(bag: str | Path, node: str, overrides: Sequence[str] = (),
            namespace: str = T.NAMESPACE, run: RecordedRun | None = None,
            fill_from: Sequence[str | Path] = ()) -> RedriveResult:
    """Re-drive ``node``'s core from the recorded inputs of ``bag``.

    :param bag: bag directory
    :param node: one of :data:`NODES`
    :param overrides: ``key=value`` / ``node:key=value``
        (:func:`~unicycle_sim.bag_run.parse_overrides`)
    :param run: the recorded run (default: read from the bag)
    :param fill_from: params files for parameters the bag's files lack
        (:func:`~unicycle_sim.bag_run.recorded_run`)
    :raises NotOurBagError: for a bag without our run metadata
    :raises BagReadError, ConfigError: when the bag or its files cannot be used
    :raises ValueError: for an unknown node
    """
    if node not in NODES:
        raise ValueError(f'redrive: --node {node!r}; allowed: {", ".join(NODES)}')
    bag = Path(bag)
    run = run or recorded_run(bag, feature='redrive', fill_from=fill_from)
    over = parse_overrides(overrides, run.files) if overrides else {}
    run = apply_overrides(run, over)
    extra, out_topic, uses_setpoint = NODES[node]
    names = {k: T.resolve(k, namespace) for k in
             (T.IMU, T.JOINT_STATES, T.SETPOINT, T.LATERAL_TORQUE_GS, T.WHEEL_TORQUE_CMD,
              T.TURNTABLE_TORQUE_CMD, T.FRICTION_STATE)}
    msgs = read_bag(bag, names.values()).messages
    by_stamp = {k: {_stamp(m): m for _, m in msgs.get(topic, [])} for k, topic in names.items()}
    warnings: list[str] = []
    stamps = set(by_stamp[T.IMU]) & set(by_stamp[T.JOINT_STATES])
    if extra is not None:
        stamps &= set(by_stamp[extra])
    lockstep = run.mode == 'lockstep'
    sp_stamps = sorted(by_stamp[T.SETPOINT])
    if uses_setpoint and lockstep:
        stamps &= set(by_stamp[T.SETPOINT])
    elif uses_setpoint:
        warnings.append('realtime bag: the controller used the newest setpoint it had '
                        'received, which is not recorded; the newest recorded setpoint '
                        'stamped at or before each step is used')
    steps = sorted(stamps)
    if not steps:
        raise BagReadError(f'{bag}: redrive {node}: no step with all of its inputs '
                           f'({names[T.IMU]}, {names[T.JOINT_STATES]}'
                           f'{", " + names[extra] if extra else ""})')
    imu_all = sorted(by_stamp[T.IMU])
    if steps[0] != imu_all[0] or len(steps) < len(imu_all):
        warnings.append(f'{len(imu_all) - len(steps)} of {len(imu_all)} sensor samples lack '
                        'another input in the bag (steps missing: a state-bearing core can '
                        'then not match)')
    adapter: Any = ADAPTERS[node](run.params, run.scenario)
    core = adapter.core
    inputs = StepInputs(run.params(node, SetpointLimits, 'setpoint_limits')
                        if uses_setpoint else None)
    torques, sats, fstate, params = [], [], [], []
    gains: list[np.ndarray] = []
    no_gains = np.full(len(GAIN_NAMES), math.nan)
    last_out: tuple[float, bool, tuple[float, ...], tuple[float, ...]] = \
        (0.0, False, (math.nan,) * len(_FRICTION_FLOATS), ())
    refused = 0
    for stamp in steps:
        meas, problem = inputs.measurement(by_stamp[T.IMU][stamp], by_stamp[T.JOINT_STATES][stamp])
        refused += problem is not None
        values: dict[str, Any] = {T.IMU: meas, T.JOINT_STATES: meas}
        if uses_setpoint:
            if lockstep:
                sp_msg = by_stamp[T.SETPOINT][stamp]
            else:
                i = bisect_right(sp_stamps, stamp) - 1
                sp_msg = by_stamp[T.SETPOINT][sp_stamps[max(i, 0)]] if sp_stamps else None
            if sp_msg is None:
                raise BagReadError(f'{bag}: redrive {node}: no setpoint recorded')
            values[T.SETPOINT], _ = inputs.setpoint(sp_msg)
        if extra is not None:
            values[extra] = float(by_stamp[extra][stamp].torque)
        try:
            out = adapter.step(values)
            torque = float(out[out_topic])
            if not math.isfinite(torque):     # the node never publishes it: holds the last
                torque = last_out[0]
            sat = bool(out[T.FRICTION_STATE].saturated) if T.FRICTION_STATE in out \
                else bool(core.saturated)
            fs = out.get(T.FRICTION_STATE)
            floats = (fs.gamma, fs.friction_estimate, fs.reference_yaw_rate,
                      fs.tracking_error) if fs is not None else last_out[2]
            par = tuple(compensator_estimates(core)[1]) if fs is not None else ()
            last_out = (torque, sat, floats, par)
        except Exception:  # noqa: BLE001 - the node holds its last outputs on a failing step
            torque, sat, floats, par = last_out
        if node == 'lateral_controller':
            try:
                gains.append(core.gains_at(meas.wheel_speed, core.omega_rate))
            except ValueError:
                gains.append(no_gains)
        torques.append(torque)
        sats.append(sat)
        fstate.append(floats)
        params.append(par)
    if refused:
        warnings.append(f'{refused} step(s) with refused sensor input (last good one held)')

    def recorded(topic: str, get: Any, default: Any = math.nan) -> list[Any]:
        table = by_stamp[topic]
        missing = [s for s in steps if s not in table]
        if missing:
            warnings.append(f'{len(missing)} step(s) without a recorded {names[topic]}')
        return [get(table[s]) if s in table else default for s in steps]

    out_name = names[out_topic]
    channels = [
        Channel(f'{out_name}.torque', 'N*m', np.array(recorded(out_topic, lambda m: m.torque)),
                np.array(torques)),
        Channel(f'{out_name}.saturated', '',
                np.array(recorded(out_topic, lambda m: float(m.saturated))),
                np.array(sats, dtype=float)),
    ]
    if node == 'friction_compensator':
        fs_name = names[T.FRICTION_STATE]
        methods = {m.method for m in by_stamp[T.FRICTION_STATE].values()}
        if len(methods) > 1:
            warnings.append(f'friction.method changed while running ({", ".join(sorted(methods))}):'
                            ' runtime parameter changes are not replayed')
        for i, (fname, unit) in enumerate(_FRICTION_FLOATS):
            channels.append(Channel(
                f'{fs_name}.{fname}', unit,
                np.array(recorded(T.FRICTION_STATE, lambda m, f=fname: getattr(m, f))),
                np.array([f[i] for f in fstate])))
        rec_par = np.empty(len(steps), dtype=object)
        rec_par[:] = recorded(T.FRICTION_STATE, lambda m: tuple(float(x) for x in m.parameters),
                              None)
        new_par = np.empty(len(steps), dtype=object)
        new_par[:] = params
        channels.append(Channel(f'{fs_name}.parameters', '', rec_par, new_par))
    internals: dict[str, np.ndarray] = {}
    if gains:
        g = np.array(gains)
        internals = {f'gain.{n}': g[:, i] for i, n in enumerate(GAIN_NAMES)}
    return RedriveResult(node, bag, np.array(steps, dtype=np.int64), channels, over,
                         list(dict.fromkeys(warnings)), internals)


def plot_redrive(result: RedriveResult, path: str | Path) -> Path:
    """Recorded vs re-driven outputs and their difference, one row per float output (PNG)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    chans = [c for c in result.channels if c.recorded.dtype != object and c.unit]
    fig = Figure(figsize=(11, 2.6 * len(chans) + 0.6), layout='constrained')
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(chans), 2, sharex=True, squeeze=False)
    t = result.t
    for (ax, dax), c in zip(axes, chans):
        ax.plot(t, c.recorded, '-', lw=1.0, label='recorded')
        ax.plot(t, c.redriven, '--', lw=1.0, label='re-driven')
        ax.set_ylabel(f'{c.name.rsplit("/", 1)[-1]} [{c.unit}]')
        ax.grid(True, lw=0.3)
        ax.legend(loc='upper right', fontsize='small')
        dax.plot(t, c.redriven - c.recorded, lw=1.0, color='C3')
        dax.set_ylabel(f'difference [{c.unit}]')
        dax.grid(True, lw=0.3)
    for ax in axes[-1]:
        ax.set_xlabel('time [s]')
    over = ', '.join(f'{k}={v}' for p in result.overrides.values() for k, v in p.items())
    fig.suptitle(f'redrive {result.node}: {over or "the bag parameters"}')
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    return path


def redrive_figures(result: RedriveResult, names: Sequence[str], out_dir: str | Path,
                    namespace: str = T.NAMESPACE) -> list[Path]:
    """The thesis-style figure sets ``names`` of the bag's run
    (:func:`unicycle_analysis.cli.draw_figures`), with the core's internals (the lateral
    controller's scheduled gains) as extra series."""
    run = load_run(result.bag, namespace)
    stamps = run.start_stamp_ns + np.round(run.t * 1e9).astype(np.int64)
    where = {int(s): i for i, s in enumerate(result.stamps_ns)}
    idx = np.array([where.get(int(s), -1) for s in stamps])
    extra = {k: np.where(idx >= 0, v[np.clip(idx, 0, None)], math.nan)
             for k, v in result.internals.items()}
    return draw_figures(result.bag, names, out_dir, namespace, extra=extra, run=run)


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``redrive``."""
    ap = argparse.ArgumentParser(prog='redrive', description=__doc__.split('\n')[0])
    ap.add_argument('bag', type=Path)
    ap.add_argument('--node', required=True, choices=list(NODES))
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='parameter override, e.g. lateral.law=feedback_lti (repeatable)')
    ap.add_argument('--out', type=Path, help='directory of redrive.txt and redrive.png '
                                             '(default: <bag>_redrive_<node> beside the bag)')
    ap.add_argument('--namespace', default=T.NAMESPACE)
    ap.add_argument('--figure', action='append', default=[], metavar='NAME',
                    help='also draw these thesis-style figure sets into --out, with the '
                         'core\'s scheduled gains: ' + ', '.join(figure_names()) + ', all')
    ap.add_argument('--fill-missing', nargs='?', const='config', metavar='DIR',
                    help='params the bag\'s files lack (a bag older than the code) from the '
                         'params files of DIR (default: the current config/)')
    args = ap.parse_args(None if argv is None else list(argv))
    bad = [n for n in args.figure if n != 'all' and n not in figure_names()]
    if bad:
        ap.error(f'unknown figure(s) {", ".join(bad)}')
    try:
        result = redrive(args.bag, args.node, args.set, args.namespace,
                         fill_from=fill_files(args.fill_missing))
    except (BagReadError, ConfigError, ParameterError, ValueError) as err:
        print(f'redrive: {err}{missing_hint(err)}', file=sys.stderr)
        return 2
    text = result.table()
    print(text)
    out = args.out or args.bag.with_name(f'{args.bag.name}_redrive_{args.node}')
    for path in redrive_figures(result, args.figure, out, args.namespace) \
            if args.figure else []:
        print(f'figure {path}')
    if args.set:
        out.mkdir(parents=True, exist_ok=True)
        (out / 'redrive.txt').write_text(text + '\n', encoding='utf-8')
        print(f'table {out / "redrive.txt"}\nplot  {plot_redrive(result, out / "redrive.png")}')
        return 0
    return 0 if result.identical() else 1


if __name__ == '__main__':
    sys.exit(main())
