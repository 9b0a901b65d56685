"""Sinusoidal wheel-speed sweeps of the lateral laws on the emulated plant (fig 4.14).

The thesis (fig 4.14a/b) drives the wheel speed as Omega(t) = 2.1 + 2 sin(2 pi f t) in
simulation of the linear lateral model and finds the feedback-linearized law (no
Omega-dot term) unstable near 0.8 Hz while the feedback-LTI'd law stays stable.  The LPV
reproduction is :mod:`unicycle_control.lpv_sim` (tests: ``test_ch4_verdicts.py``).  This
module runs the same experiment on the *plant* -- linear or nonlinear, in-process, with
the longitudinal controller tracking a sinusoidal wheel-speed setpoint (the scenario
format's ``speed_profile``, :class:`unicycle_scenario.timeline.SpeedProfile`) -- and reports per
law and frequency whether the robot stays up and how large the roll gets::

    python -m unicycle_sim.sweep --fidelity nonlinear --laws feedback_lti,feedback_linearized

The setpoint cannot follow the thesis's profile exactly: its minimum, 0.1 rad/s, is below
the accepted setpoint range (0.5 rad/s, ``setpoint_limits``), so the default profile is
2.6 +- 2 rad/s (minimum 0.6 rad/s), which makes Omega-dot/Omega -- the quantity that
destabilizes the law without the Omega-dot term -- about 6x smaller than the thesis's.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Sequence

import numpy as np

from unicycle_model.signals import Setpoint
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_scenario.timeline import SetpointTimeline, SpeedProfile

from .inprocess import run_inprocess

__all__ = ['sweep']


def sweep(laws: Sequence[str], frequencies: Sequence[float], fidelity: str = 'linear',
          mean: float = 2.6, amplitude: float = 2.0, duration: float = 30.0,
          heading_servo: bool = False) -> list[dict[str, object]]:
    """Run each law at each frequency; one row per run.

    :returns: rows with ``law``, ``f_hz``, ``fell``, ``fall_time`` [s or None],
        ``max_roll_deg`` (second half of the run), ``speed_min``/``speed_max`` [rad/s]
        (true wheel speed after the first quarter).
    """
    base = resolve_scenario('straight')
    rows = []
    for law in laws:
        for f in frequencies:
            timeline = SetpointTimeline(
                Setpoint(mean, 0.0),
                speed_profile=SpeedProfile('sinusoid', 0.0, mean=mean, amplitude=amplitude,
                                           frequency=f))
            sc = dataclasses.replace(
                base, duration=duration, timeline=timeline,
                node_params={'lateral_controller': {'lateral.law': law,
                                                    'lateral.heading_servo': heading_servo},
                             'plant': {'plant.fidelity': fidelity}})
            run = run_inprocess(default_params_files(), sc)
            roll = np.array([t.roll for t in run.truth])
            speed = np.array([t.wheel_speed for t in run.truth])
            n = len(roll)
            rows.append({'law': law, 'f_hz': f, 'fell': run.fell,
                         'fall_time': run.sim_time if run.fell else None,
                         'max_roll_deg': float(np.max(np.abs(roll[n // 2:]))) * 180 / math.pi,
                         'speed_min': float(speed[n // 4:].min()),
                         'speed_max': float(speed[n // 4:].max())})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--fidelity', default='linear', choices=('linear', 'nonlinear'))
    ap.add_argument('--laws', default='feedback_lti,feedback_linearized,lqr_schedule')
    ap.add_argument('--frequencies', default='0.4,0.8,1.2,2.0', help='Hz, comma-separated')
    ap.add_argument('--mean', type=float, default=2.6)
    ap.add_argument('--amplitude', type=float, default=2.0)
    ap.add_argument('--duration', type=float, default=30.0)
    ap.add_argument('--heading-servo', action='store_true')
    args = ap.parse_args(argv)
    rows = sweep(args.laws.split(','), [float(x) for x in args.frequencies.split(',')],
                 args.fidelity, args.mean, args.amplitude, args.duration, args.heading_servo)
    print(f'| law | f [Hz] | fell | max roll, 2nd half [deg] | wheel speed [rad/s] |  '
          f'({args.fidelity} plant, setpoint {args.mean} + {args.amplitude} sin(2 pi f t))')
    print('|---|---:|---|---:|---|')
    for r in rows:
        fell = f'at {r["fall_time"]:.1f} s' if r['fell'] else 'no'
        print(f'| {r["law"]} | {r["f_hz"]:.2f} | {fell} | {r["max_roll_deg"]:.2f} | '
              f'{r["speed_min"]:.2f}–{r["speed_max"]:.2f} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
