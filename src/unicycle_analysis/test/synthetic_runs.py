"""Synthetic runs, and bags written by rosbags (a writer independent of ours)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from unicycle_bag.run_series import RunSeries
from unicycle_model.signals import Setpoint, TruthState

PERIOD = 1.0 / 18.2
PERIOD_NS = 54_945_055
REPO = Path(__file__).resolve().parents[3]
SCENARIOS = REPO / 'config' / 'scenarios'
#: A steady straight run's scenario text, the base of the campaign tests (its criteria
#: bound |roll| at 5 deg).
STEADY_SCENARIO = """\
name: s
duration: 39.7
seed: 1
initial: {wheel_speed: 3.3}
setpoints: []
criteria: {no_fall: true, max_abs_roll_deg: 5.0}
"""


def make_run(n: int = 728, roll: Callable[[float], float] = lambda t: 0.0,
             wheel_speed: Callable[[float], float] | None = None,
             heading: Callable[[float], float] | None = None,
             setpoint: Callable[[float], Setpoint] = lambda t: Setpoint(3.3, 0.0),
             **flags: Callable[[float], bool]) -> RunSeries:
    """A run of ``n`` steps whose truth follows the given functions of time."""
    t = [k * PERIOD_NS * 1e-9 for k in range(n)]
    sps = [setpoint(x) for x in t]
    truths = []
    for x, sp in zip(t, sps):
        kwargs = {k: bool(f(x)) for k, f in flags.items()}
        truths.append(TruthState(
            roll=roll(x), wheel_speed=wheel_speed(x) if wheel_speed else sp.wheel_speed,
            heading=heading(x) if heading else sp.heading, **kwargs))
    return RunSeries.from_samples(t, truths, sps, [0.0] * n, [0.0] * n, period=PERIOD)


def _unicycle_msg_dir() -> Path | None:
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        d = Path(prefix) / 'share' / 'unicycle_msgs' / 'msg'
        if d.is_dir():
            return d
    return None


def write_rosbags_bag(path: Path, store, n: int, truth_fn, setpoint_fn=None,
                      torque_fn=None, joint_names=('wheel_joint', 'turntable_joint'),
                      setpoint_every: int = 1, namespace: str = '/unicycle') -> None:
    """Write a synthetic run with rosbags' own writer (MCAP storage, rosbag2 v9)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    T = store.types

    def header(ns: int):
        return T['std_msgs/msg/Header'](
            stamp=T['builtin_interfaces/msg/Time'](sec=ns // 10**9, nanosec=ns % 10**9),
            frame_id='')

    truth_fields = [f for f in T['unicycle_msgs/msg/PlantTruth'].__dataclass_fields__
                    if f not in ('header', '__msgtype__', 'run_id')]

    def run_id(msgtype: str) -> dict:
        # the run id of our messages: a synthetic run has none (0)
        return {'run_id': 0} if 'run_id' in T[msgtype].__dataclass_fields__ else {}
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c_truth = w.add_connection(f'{namespace}/truth', 'unicycle_msgs/msg/PlantTruth',
                                   typestore=store)
        c_sp = w.add_connection(f'{namespace}/setpoint', 'unicycle_msgs/msg/Setpoint',
                                typestore=store)
        c_wt = w.add_connection(f'{namespace}/wheel/torque_cmd',
                                'unicycle_msgs/msg/TorqueCommand', typestore=store)
        c_js = w.add_connection(f'{namespace}/joint_states', 'sensor_msgs/msg/JointState',
                                typestore=store)
        for k in range(n):
            ns = k * PERIOD_NS
            t = ns * 1e-9
            values = {f: 0.0 for f in truth_fields}
            values.update({f: False for f in ('yaw_stuck', 'wheel_saturated',
                                              'turntable_saturated', 'fallen',
                                              'turntable_overspeed', 'adc_wheel_saturated',
                                              'adc_turntable_saturated')})
            values['surface'] = 'tile'
            values.update(truth_fn(t))
            msg = T['unicycle_msgs/msg/PlantTruth'](header=header(ns), **values,
                                                    **run_id('unicycle_msgs/msg/PlantTruth'))
            w.write(c_truth, ns, store.serialize_cdr(msg, 'unicycle_msgs/msg/PlantTruth'))
            if setpoint_fn is not None and k % setpoint_every == 0:
                ws, hd = setpoint_fn(t)
                sp = T['unicycle_msgs/msg/Setpoint'](header=header(ns), wheel_speed=ws,
                                                     heading=hd, hold=False,
                                                     **run_id('unicycle_msgs/msg/Setpoint'))
                w.write(c_sp, ns, store.serialize_cdr(sp, 'unicycle_msgs/msg/Setpoint'))
            if torque_fn is not None:
                cmd = T['unicycle_msgs/msg/TorqueCommand'](header=header(ns),
                                                           torque=torque_fn(t), saturated=False,
                                                           **run_id('unicycle_msgs/msg/'
                                                                    'TorqueCommand'))
                w.write(c_wt, ns, store.serialize_cdr(cmd, 'unicycle_msgs/msg/TorqueCommand'))
            js = T['sensor_msgs/msg/JointState'](
                header=header(ns), name=list(joint_names), position=np.zeros(0),
                velocity=np.array([values['wheel_speed'] + 0.01, values['turntable_speed']]),
                effort=np.zeros(0))
            w.write(c_js, ns, store.serialize_cdr(js, 'sensor_msgs/msg/JointState'))


def unicycle_typestore():
    """rosbags Jazzy typestore plus unicycle_msgs (from the installed .msg files), or
    ``None`` when unicycle_msgs is not built."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    msg_dir = _unicycle_msg_dir()
    if msg_dir is None:
        return None
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(msg_dir.glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'unicycle_msgs/msg/{path.stem}'))
    store.register(types)
    return store


__all__ = ['make_run', 'write_rosbags_bag', 'unicycle_typestore', 'PERIOD', 'PERIOD_NS',
           'SCENARIOS']
