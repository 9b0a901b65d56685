"""The bench's null graph: the product nodes with their computation taken out.

Same processes, node names, parameters, topics, messages, QoS and lockstep waits as the
graph of ``make run``, but the plant neither integrates nor measures (every step sends
the measurement and truth of t_0) and the controllers and the compensator send zero
torques without reading their inputs: what is left is the cost of the messaging and the
node glue, the ceiling the full graph is compared with (``make bench``).  The commander is
the product's.  Only the bench starts these executables (:func:`null_graph`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from unicycle_control.controller_nodes import LateralControllerNode, LongitudinalControllerNode
from unicycle_friction.compensator_node import FrictionCompensatorNode
from unicycle_msgs.msg import FrictionState
from unicycle_plant.plant_node import PlantNode
from unicycle_ros.convert import to_time
from unicycle_ros.node import main_for
from unicycle_scenario.graph import Graph, NodeSpec

__all__ = ['NullPlantNode', 'NullLongitudinalControllerNode', 'NullLateralControllerNode',
           'NullFrictionCompensatorNode', 'null_graph', 'PACKAGE', 'PREFIX']

#: the package of the null nodes' executables, and their names' prefix
PACKAGE = 'unicycle_bench'
PREFIX = 'null_'


class NullPlantNode(PlantNode):
    """The plant node sending t_0's measurement and truth every step, integrating nothing
    (no plant-side verdicts in the run report)."""

    VERDICTS = False

    def measure(self) -> Any:
        return self.initial_measurement

    def advance(self, wheel: float, turntable: float) -> Any:
        return self.initial_truth


class NullLongitudinalControllerNode(LongitudinalControllerNode):
    """The longitudinal controller node sending a zero torque each step."""

    def step_outputs(self, stamp_ns: int, got: dict[str, Any]) -> list[tuple[Any, Any]]:
        return [(self._pub, self._torque_out(0.0, stamp_ns))]


class NullLateralControllerNode(LateralControllerNode):
    """The lateral controller node sending a zero torque each step."""

    def step_outputs(self, stamp_ns: int, got: dict[str, Any]) -> list[tuple[Any, Any]]:
        return [(self._pub, self._torque_out(0.0, stamp_ns))]


class NullFrictionCompensatorNode(FrictionCompensatorNode):
    """The compensator node sending a zero torque and an empty friction state each step."""

    def __init__(self) -> None:
        super().__init__()
        self._null_state = FrictionState(run_id=self.graph.run_id)

    def step_outputs(self, stamp_ns: int, got: dict[str, Any]) -> list[tuple[Any, Any]]:
        cmd, _ = self._out(0.0, stamp_ns)
        self._null_state.header.stamp = to_time(stamp_ns)
        return [(self._cmd_pub, cmd), (self._state_pub, self._null_state)]


#: the null node of each product node (by node name)
_NULL_NODES = {'plant': NullPlantNode,
               'longitudinal_controller': NullLongitudinalControllerNode,
               'lateral_controller': NullLateralControllerNode,
               'friction_compensator': NullFrictionCompensatorNode}


def null_graph(graph: Graph) -> Graph:
    """``graph`` with the time source and the fixed nodes replaced by their null nodes
    (executables ``null_<executable>`` of :data:`PACKAGE`); commander and recorder kept."""
    def null(spec: NodeSpec) -> NodeSpec:
        if spec.name not in _NULL_NODES:
            return spec
        return dataclasses.replace(spec, package=PACKAGE,
                                   executable=PREFIX + spec.executable)
    return dataclasses.replace(graph, time_source=null(graph.time_source),
                               nodes=tuple(null(n) for n in graph.nodes))


plant_main = main_for(NullPlantNode)
longitudinal_main = main_for(NullLongitudinalControllerNode)
lateral_main = main_for(NullLateralControllerNode)
compensator_main = main_for(NullFrictionCompensatorNode)
