"""The bag of an in-process run, written as the graph's recorder writes it.

:class:`BagRecorder` is a :class:`~unicycle_sim.inprocess.StepObserver`: each step's
messages -- built as the graph's nodes build them (:mod:`unicycle_bag.step_messages`), the
robot view that ``robot_state`` publishes included -- go through the recorder's bag writer
(:class:`unicycle_bag.bag_writer.BagWriter`) with the recorder's topics and QoS
(:func:`unicycle_bag.recorder_config.graph_topic_entries`, ``/diagnostics`` left out: no
node runs), logged at their stamps, and the run metadata record names the files that
re-run it.  The commander publishes the scenario's setpoint
(before the controllers' validation), and answers the last step with the setpoint of the
next one too, as the scenario commander does.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from unicycle_bag.bag_writer import BagWriter, TopicSpec
from unicycle_bag.recorder_config import graph_topic_entries, run_metadata
from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, Setpoint, TruthState
from unicycle_scenario import topics as T
from unicycle_scenario.bag_format import RUN_METADATA_NAME
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph
from unicycle_scenario.run_params import scenario_view_params
from unicycle_scenario.spec import Scenario
from unicycle_viz.view import RobotView

from .bag_run import compensator_estimates
from .inprocess import CoreAdapter

__all__ = ['BagRecorder']


class BagRecorder:
    """Records every step of an in-process run into the bag ``directory``.

    :param directory: the new bag directory
    :param files: the params files and the scenario file of the run (its run metadata)
    :param info: the run metadata's text fields (scenario, seed, mode, runner ...)
    :param published: the setpoint the commander publishes at a stamp [ns]
    :param graph: the graph whose topics are recorded
    """

    def __init__(self, directory: str | Path, files: Sequence[str | Path],
                 info: Mapping[str, str], published: Callable[[int], Setpoint],
                 graph: Graph = DEFAULT_GRAPH) -> None:
        self.published = published
        self.graph = graph
        specs = [TopicSpec(T.resolve(e.name), e.type, e.qos)
                 for e in graph_topic_entries(graph) if e.name != T.DIAGNOSTICS]
        self.writer = BagWriter(directory, specs)
        self.writer.add_metadata(RUN_METADATA_NAME, run_metadata(list(files), dict(info)))
        self.encoder: Any = None
        self.period_ns = 0
        self.steps = 0

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the bag (its summary and final ``metadata.yaml``)."""
        self.writer.close()

    def start(self, robot: RobotParams, period_ns: int, scenario: Scenario) -> None:
        from unicycle_bag.step_messages import StepEncoder  # ROS messages: only for bags
        from unicycle_viz.view_messages import ViewMessages
        view = None
        if any(spec.name == 'robot_state' for spec in self.graph.observers):
            view = ViewMessages(RobotView(robot, scenario.environment, period_ns * 1e-9,
                                          scenario_view_params(scenario)['initial_heading']))
        self.encoder = StepEncoder(robot.sensors.vertical_gyro_noise ** 2,
                                   robot.sensors.rate_gyro_noise ** 2, view=view)
        self.period_ns = period_ns
        for topic, data in self.encoder.latched(0):
            self.writer.write(topic, data, 0)

    def step(self, stamp_ns: int, raw: Measurement, truth: TruthState,
             values: Mapping[str, Any], cores: Mapping[str, CoreAdapter], last: bool) -> None:
        lon: Any = cores.get('longitudinal_controller')
        lat: Any = cores.get('lateral_controller')
        comp: Any = cores.get('friction_compensator')
        out = values[T.FRICTION_STATE]
        for topic, data in self.encoder.step(
                stamp_ns, raw, truth, self.published(stamp_ns),
                (values[T.WHEEL_TORQUE_CMD], bool(lon.core.saturated) if lon else False),
                (values[T.LATERAL_TORQUE_GS], bool(lat.core.saturated) if lat else False),
                (out.gamma, out.saturated), out,
                comp.core.params.method if comp else '',
                compensator_estimates(comp.core) if comp else ((), (), ())):
            self.writer.write(topic, data, stamp_ns)
        self.steps += 1
        if last:        # the commander answers step k with the setpoints of t_k and t_{k+1}
            nxt = stamp_ns + self.period_ns
            topic, data = self.encoder.setpoint(self.published(nxt), nxt)
            self.writer.write(topic, data, nxt)
