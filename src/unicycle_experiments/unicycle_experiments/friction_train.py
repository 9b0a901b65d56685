"""``friction_train``: off-line pre-training of the neural-network friction estimator (ch 3).

Bags of runs (typically of the baseline compensator, eq 2.14, as in the thesis) in; a
weights file (:func:`unicycle_friction.neural.save_weights`) and a training-curve PNG
out.  For each bag (:func:`unicycle_bag.bag_reader.load_run`) every pair of
consecutive samples k, k+1 before a fall gives one training sample: the network inputs at
k (yaw rate, wheel speed, Gamma_gs, roll rate as chosen) and the teacher F_k of eq 3.12
(:func:`unicycle_friction.yaw_model.friction_teacher`, with the command actually applied
over the sample, ``turntable/torque_cmd``).  Training is the same per-sample delta rule
as on-line (:meth:`~unicycle_friction.neural.FrictionNetwork.train_epoch`), shuffled, for
``--epochs`` passes; a per-epoch table of the RMS error F_hat - F on the training and the
held-out samples is printed.  ``--prune`` then removes weights below that fraction of the
largest of their layer (fig 3.9) and re-trains ``--prune-epochs`` passes.

This module lives in unicycle_bringup because it joins the analysis package's bag reader
and the friction core (unicycle_friction must not import unicycle_analysis).
"""

from __future__ import annotations

import argparse
import datetime
import shlex
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from unicycle_bag.bag_reader import BagReadError, load_run
from unicycle_bag.run_series import RunSeries
from unicycle_friction.neural import (
    INPUT_NAMES,
    FrictionNetwork,
    NetworkWeights,
    init_weights,
    save_weights,
)
from unicycle_friction.yaw_model import YawModel, friction_teacher
from unicycle_model.config import ConfigError, load_robot_params
from unicycle_scenario.locate import default_params_files

__all__ = ['TrainingSet', 'training_set', 'TrainResult', 'train', 'plot_training', 'main']

#: Inputs of the initial (unpruned) network: fig 3.9 starts from three.
DEFAULT_INPUTS = ('yaw_rate', 'wheel_speed', 'torque_gs')


@dataclass
class TrainingSet:
    """Training samples: raw inputs (n, n_in) and eq 3.12 teachers (n,) [N*m, yaw axis].

    :param runs: for each bag, its name and the number of samples it gave.
    """

    inputs: tuple[str, ...]
    u: np.ndarray
    teacher: np.ndarray
    runs: list[tuple[str, int]] = field(default_factory=list)


def _input_series(run: RunSeries) -> dict[str, np.ndarray]:
    return {'yaw_rate': run.imu['yaw_rate'], 'wheel_speed': run.joints['wheel_speed'],
            'torque_gs': run.lateral_torque_gs, 'roll_rate': run.imu['roll_rate']}


def samples_of_run(run: RunSeries, model: YawModel,
                   inputs: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """The training samples of one run (see the module docstring).

    :returns: ``(u, teacher)``: raw inputs (n, n_in) and F_k [N*m, yaw axis]; samples with
        any non-finite value, and everything from the first fall on, are left out.
    """
    series = _input_series(run)
    yaw, roll, wheel = run.imu['yaw_rate'], run.imu['roll_rate'], run.joints['wheel_speed']
    gamma = run.turntable_torque_cmd
    fallen = np.flatnonzero(run.truth['fallen'])
    end = int(fallen[0]) if fallen.size else run.steps
    u_rows: list[np.ndarray] = []
    teach: list[float] = []
    for k in range(max(0, end - 1)):
        f = friction_teacher(model, float(yaw[k]), float(roll[k]), float(wheel[k]),
                             float(gamma[k]), float(yaw[k + 1]))
        row = np.array([series[n][k] for n in inputs], dtype=float)
        if np.isfinite(f) and np.all(np.isfinite(row)):
            u_rows.append(row)
            teach.append(f)
    if not teach:
        return np.zeros((0, len(inputs))), np.zeros(0)
    return np.array(u_rows), np.array(teach)


def training_set(bags: Sequence[str | Path], model: YawModel,
                 inputs: Sequence[str] = DEFAULT_INPUTS) -> TrainingSet:
    """Samples of every bag (:func:`samples_of_run`), concatenated.

    :raises BagReadError: for a bag that cannot be read, or when no bag gives a sample.
    """
    us, ts, runs = [], [], []
    for bag in bags:
        u, t = samples_of_run(load_run(bag), model, inputs)
        us.append(u)
        ts.append(t)
        runs.append((str(bag), len(t)))
    n = sum(len(t) for t in ts)
    if n == 0:
        raise BagReadError(f'{", ".join(str(b) for b in bags)}: no training samples (need '
                           'imu, joint_states, lateral/torque_gs and turntable/torque_cmd)')
    return TrainingSet(tuple(inputs), np.concatenate(us), np.concatenate(ts), runs)


@dataclass
class TrainResult:
    """What :func:`train` did.

    :param table: per epoch ``(epoch, phase, train RMS, held-out RMS)`` [N*m]; epoch 0 is
        the untrained network.
    :param zero_rms: RMS of the teacher itself (the error of F_hat = 0) on train, held-out.
    """

    network: FrictionNetwork
    table: list[tuple[int, str, float, float]]
    zero_rms: tuple[float, float]
    pruned: int = 0
    structure_before: str = ''


def train(data: TrainingSet, hidden: int = 6, epochs: int = 30, rate: float = 0.05,
          prune: float = 0.0, prune_epochs: int = 10, holdout: float = 0.2,
          output_scale: float | None = None, seed: int = 0) -> TrainResult:
    """Train a fresh network on ``data`` (per-sample back-propagation, shuffled).

    Normalization from the data: wheel speed centred on its mean, every input divided by
    twice its standard deviation (signed rates and torques keep offset 0: friction is odd
    in them); output scale 1.5 times the 99th percentile of |F| unless given.

    :param hidden: hidden units.
    :param epochs: passes before pruning.
    :param rate: learning rate [1].
    :param prune: relative pruning threshold (0: no pruning).
    :param prune_epochs: passes after pruning.
    :param holdout: fraction of samples held out (chosen at random with ``seed``).
    :param output_scale: F_hat at a saturated output [N*m]; default from the data.
    :param seed: initial weights and sample order.
    """
    rng = np.random.default_rng(seed)
    n = len(data.teacher)
    perm = rng.permutation(n)
    n_hold = int(round(holdout * n)) if n > 4 else 0
    hold, fit = perm[:n_hold], perm[n_hold:]
    u_fit, t_fit = data.u[fit], data.teacher[fit]
    u_hold, t_hold = data.u[hold], data.teacher[hold]
    offset = np.zeros(len(data.inputs))
    if 'wheel_speed' in data.inputs:
        j = data.inputs.index('wheel_speed')
        offset[j] = float(np.mean(u_fit[:, j]))
    scale = np.maximum(2.0 * np.std(u_fit - offset if offset.any() else u_fit, axis=0), 1e-3)
    out_scale = output_scale if output_scale is not None else \
        max(0.1, 1.5 * float(np.percentile(np.abs(t_fit), 99)))
    net = FrictionNetwork(init_weights(data.inputs, hidden, offset, scale, out_scale, seed))

    def rms(u: np.ndarray, t: np.ndarray) -> float:
        return net.rms_error(u, t) if len(t) else float('nan')

    def zero(t: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.clip(t, -out_scale, out_scale) ** 2))) \
            if len(t) else float('nan')

    table = [(0, 'init', rms(u_fit, t_fit), rms(u_hold, t_hold))]
    for e in range(1, epochs + 1):
        net.train_epoch(u_fit, t_fit, rate, rng.permutation(len(t_fit)))
        table.append((e, 'train', rms(u_fit, t_fit), rms(u_hold, t_hold)))
    result = TrainResult(net, table, (zero(t_fit), zero(t_hold)))
    if prune > 0.0:
        result.structure_before = net.weights().structure()
        result.pruned = net.prune(prune)
        table.append((epochs, 'pruned', rms(u_fit, t_fit), rms(u_hold, t_hold)))
        for e in range(epochs + 1, epochs + prune_epochs + 1):
            net.train_epoch(u_fit, t_fit, rate, rng.permutation(len(t_fit)))
            table.append((e, 'retrain', rms(u_fit, t_fit), rms(u_hold, t_hold)))
    return result


def format_table(result: TrainResult) -> str:
    """The per-epoch error table (text)."""
    lines = ['epoch  phase     train RMS [N*m]  held-out RMS [N*m]',
             f'    -  F_hat=0   {result.zero_rms[0]:15.4f}  {result.zero_rms[1]:18.4f}']
    lines += [f'{e:5d}  {phase:8s}  {tr:15.4f}  {ho:18.4f}'
              for e, phase, tr, ho in result.table]
    return '\n'.join(lines)


def plot_training(path: str | Path, result: TrainResult, data: TrainingSet,
                  first_run_samples: int) -> Path:
    """PNG: training curve (RMS per epoch) and, like fig 3.10, the teacher and the
    network's estimate over the first run's samples."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1)
    ep = [e for e, _, _, _ in result.table]
    ax1.plot(ep, [r[2] for r in result.table], 'o-', ms=3, label='training samples')
    ax1.plot(ep, [r[3] for r in result.table], 's--', ms=3, label='held-out samples')
    ax1.axhline(result.zero_rms[0], color='gray', lw=0.8, label='teacher RMS (F_hat = 0)')
    pruned = [e for e, phase, _, _ in result.table if phase == 'pruned']
    for e in pruned:
        ax1.axvline(e, color='red', lw=0.8, ls=':', label=f'pruned ({result.pruned} weights)')
    ax1.set_xlabel('epoch')
    ax1.set_ylabel('RMS of F_hat - F [N*m]')
    ax1.set_title('friction_train: NN error against the eq 3.12 teacher')
    ax1.legend(fontsize=8)
    n = min(first_run_samples, 400)
    k = np.arange(n) / 18.2
    ax2.plot(k, data.teacher[:n], lw=0.7, color='gray', label='teacher F (eq 3.12)')
    ax2.plot(k, result.network.estimate_batch(data.u[:n]), lw=1.2, label='NN estimate F_hat')
    ax2.set_xlabel('time in the first bag [s]')
    ax2.set_ylabel('yaw friction [N*m]')
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    return Path(path)


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``friction_train``."""
    ap = argparse.ArgumentParser(
        prog='friction_train',
        description='Pre-train the neural-network friction estimator (friction.method nn, '
                    'eq 3.23-3.27) on bags of runs against the eq 3.12 teacher.')
    ap.add_argument('bags', nargs='+', type=Path, help='run bag directories')
    ap.add_argument('-o', '--out', type=Path, required=True, help='weights file to write (YAML)')
    ap.add_argument('--plot', type=Path, default=None,
                    help='training-curve PNG (default: the weights file with .png)')
    ap.add_argument('--inputs', default=','.join(DEFAULT_INPUTS),
                    help=f'comma-separated inputs, of {", ".join(INPUT_NAMES)} '
                         f'(default %(default)s)')
    ap.add_argument('--hidden', type=int, default=6, help='hidden units (default %(default)s)')
    ap.add_argument('--epochs', type=int, default=30, help='passes (default %(default)s)')
    ap.add_argument('--rate', type=float, default=0.05, help='learning rate (default %(default)s)')
    ap.add_argument('--prune', type=float, default=0.0,
                    help='prune weights below this fraction of the largest of their layer '
                         '(fig 3.9; default %(default)s: none)')
    ap.add_argument('--prune-epochs', type=int, default=10,
                    help='passes after pruning (default %(default)s)')
    ap.add_argument('--holdout', type=float, default=0.2,
                    help='fraction of samples held out (default %(default)s)')
    ap.add_argument('--output-scale', type=float, default=None,
                    help='F_hat of a saturated output [N*m] (default: from the data)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--robot', type=Path, default=None,
                    help='robot params file for the eq 3.8 model (default: config/robot.yaml)')
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``friction_train``; returns the exit code (0 ok, 2 bad input)."""
    args = build_parser().parse_args(argv)
    inputs = tuple(s.strip() for s in args.inputs.split(',') if s.strip())
    bad = [n for n in inputs if n not in INPUT_NAMES]
    if bad or not inputs:
        print(f'friction_train: --inputs {args.inputs!r}: expected names of '
              f'{", ".join(INPUT_NAMES)}', file=sys.stderr)
        return 2
    for name, value, low in (('--hidden', args.hidden, 1), ('--epochs', args.epochs, 1),
                             ('--prune-epochs', args.prune_epochs, 0)):
        if value < low:
            print(f'friction_train: {name} {value}: must be >= {low}', file=sys.stderr)
            return 2
    if not (0.0 <= args.prune < 1.0 and 0.0 <= args.holdout < 1.0 and args.rate > 0.0):
        print('friction_train: --prune and --holdout must be in [0, 1), --rate > 0',
              file=sys.stderr)
        return 2
    try:
        files = [args.robot] if args.robot else default_params_files()
        model = YawModel.from_robot(load_robot_params(files, '/unicycle/friction_compensator'))
        data = training_set(args.bags, model, inputs)
    except (BagReadError, ConfigError) as err:
        print(f'friction_train: {err}', file=sys.stderr)
        return 2
    for bag, n in data.runs:
        print(f'{bag}: {n} samples')
    result = train(data, args.hidden, args.epochs, args.rate, args.prune, args.prune_epochs,
                   args.holdout, args.output_scale, args.seed)
    print(format_table(result))
    weights = result.network.weights()
    if result.pruned:
        print(f'pruned {result.pruned} weights: {result.structure_before} -> '
              f'{weights.structure()}')
    final = result.table[-1]
    meta = {
        'made_by': 'friction_train ' + ' '.join(shlex.quote(str(a)) for a in
                                                (sys.argv[1:] if argv is None else argv)),
        'date': datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%dT%H:%M:%SZ'),
        'bags': ', '.join(f'{Path(b).parent.name}/{Path(b).name} ({n} samples)'
                          for b, n in data.runs),
        'teacher': 'eq 3.12 from the applied turntable command (yaw_model.friction_teacher)',
        'epochs': str(final[0]),
        'train_rms_N_m': f'{final[2]:.4f}',
        'holdout_rms_N_m': f'{final[3]:.4f}',
        'teacher_rms_N_m': f'{result.zero_rms[0]:.4f}',
        'structure': weights.structure(),
    }
    weights = NetworkWeights(weights.inputs, weights.input_offset, weights.input_scale,
                             weights.output_scale, weights.w_hidden, weights.b_hidden,
                             weights.w_output, weights.b_output, weights.mask_hidden,
                             weights.mask_output, meta)
    out = save_weights(args.out, weights)
    plot = plot_training(args.plot or args.out.with_suffix('.png'), result, data,
                         data.runs[0][1])
    print(f'wrote {out} ({weights.structure()}) and {plot}')
    return 0


def main_entry() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == '__main__':  # pragma: no cover
    main_entry()
