"""Command loss on the plant core: how long the robot stays up after a torque input goes
silent, for each loss policy of :class:`unicycle_lockstep.command_slot.CommandSlot`.

The in-process graph (the same cores as the nodes) runs the ``default`` scenario; from
``t_loss`` the chosen inputs are no longer delivered, and the plant applies what a
:class:`CommandSlot` with that policy gives.  Helper of ``test_command_loss.py``.
"""

from __future__ import annotations

import dataclasses
import math

from unicycle_lockstep.command_slot import CommandSlot
from unicycle_model.params import RobotParams
from unicycle_model.timebase import period_ns
from unicycle_plant.params import PlantParams
from unicycle_plant.plant import InitialCondition, Plant
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import scenario_node_overrides, scenario_plant_params
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim import inprocess as ip


def time_up_after_loss(policy: str, lost: tuple[str, ...], t_loss: float = 6.0,
                       horizon: float = 10.0, seed: int = 1, max_age: int = 3,
                       grace: int = 1000) -> float:
    """Seconds the robot stays up after ``lost`` inputs (``wheel``, ``turntable``) fall
    silent at ``t_loss`` [s], capped at ``horizon`` [s]."""
    files = default_params_files()
    scenario = dataclasses.replace(resolve_scenario('default'), seed=seed)
    over = scenario_node_overrides(scenario, files, DEFAULT_GRAPH)

    def params(node, cls, prefix):
        return ip.node_paramset(files, node, cls, prefix, over.get(node, {}))

    over['plant'] = {**{f'plant.{k}': v for k, v in scenario_plant_params(scenario).items()},
                     **over.get('plant', {})}
    robot = params('plant', RobotParams, 'robot')
    pp = params('plant', PlantParams, 'plant')
    cores = [ip.ADAPTERS[s.name](params, scenario) for s in DEFAULT_GRAPH.compute_order()]
    plant = Plant(robot, pp, scenario.seed)
    plant.reset(InitialCondition(wheel_speed=pp.initial_wheel_speed, heading=pp.initial_heading,
                                 roll=pp.initial_roll, pitch=pp.initial_pitch))
    period = period_ns(robot.sensors.sample_rate)
    slots = {n: CommandSlot(n, period, max_age, grace, policy) for n in ('wheel', 'turntable')}
    topic = {'wheel': T.WHEEL_TORQUE_CMD, 'turntable': T.TURNTABLE_TORQUE_CMD}
    k_loss = round(t_loss * 1e9 / period)
    k_end = k_loss + math.ceil(horizon * 1e9 / period)
    for k in range(k_end + 1):
        stamp = k * period
        m = plant.measure()
        roll, pitch = ip.roll_pitch_roundtrip(m.roll, m.pitch)
        m = dataclasses.replace(m, roll=roll, pitch=pitch)
        truth = plant.truth()
        if truth.fallen:
            return max(0.0, (k - k_loss) * period * 1e-9)
        values = {T.CLOCK: stamp, T.IMU: m, T.JOINT_STATES: m, T.TRUTH: truth}
        for core in cores:
            values.update(core.step(values))
        for name, slot in slots.items():
            if k < k_loss or name not in lost:
                slot.offer(stamp, values[topic[name]], stamp)
        plant.step(*(slots[n].at(stamp).value for n in ('wheel', 'turntable')))
    return horizon


if __name__ == '__main__':
    for lost in (('wheel',), ('turntable',), ('wheel', 'turntable')):
        for policy in ('zero', 'hold', 'decay'):
            ups = [time_up_after_loss(policy, lost, seed=s) for s in (1, 2, 3)]
            print(f'{"+".join(lost):16s} {policy:6s} ' + ' '.join(f'{u:5.2f}' for u in ups))
