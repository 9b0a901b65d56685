"""The node graph's topology as data: nodes, their inputs and outputs, swappable roles.

Everything that depends on who talks to whom is derived from :class:`Graph` — the
processes the graph runner starts (:attr:`Graph.start_order`), the participants the time
master waits for (:meth:`Graph.participants`), the topics the time master waits for
(:meth:`Graph.step_inputs`), the recorder's topic list (:meth:`Graph.recorded_topics`),
the launch file's entries, and the order in which the in-process runner calls the cores
(:meth:`Graph.compute_order`) — so adding a participant is one entry here.

Data flow of one step k (docs/design.md, lockstep time): the time source publishes
``/clock``, ``imu``, ``joint_states``, ``truth`` stamped t_k; the commander answers with
``setpoint``; the controllers and the compensator compute; the time source integrates to
t_{k+1} with the torque commands stamped t_k.

Observers (:data:`OBSERVERS`: ``robot_state``) watch the step's messages off its path:
they start and are waited for at start-up like every participant, but nobody in the step
waits for what they publish, and the in-process runner does not call them.

Roles that can be swapped: ``commander`` (``scenario``: plays a scenario file) and
``time_source`` (``plant``: the emulator).  An implementation of a role is a
:class:`NodeSpec` registered in :data:`ROLES`; :func:`build_graph` picks one per role.
No ROS import.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from . import topics as T

__all__ = ['NodeSpec', 'Graph', 'ROLES', 'FIXED_NODES', 'OBSERVERS', 'RECORDER', 'VIEWER',
           'build_graph', 'DEFAULT_GRAPH', 'QOS_CLASS']

#: QoS class of each topic (``unicycle_ros.qos`` maps a class to a profile):
#: ``stream`` reliable keep-last; ``setpoint`` reliable transient-local; ``clock``
#: reliable; ``diagnostics`` reliable keep-last; ``operator`` the rclpy / ``ros2 topic pub``
#: defaults (reliable, volatile, depth 10), so any publisher reaches the commander;
#: ``latched`` reliable transient-local keep-last 1 (``/robot_description``, ``/tf_static``
#: as robot_state_publisher offers them).
QOS_CLASS: dict[str, str] = {
    T.CLOCK: 'clock', T.IMU: 'stream', T.JOINT_STATES: 'stream', T.TRUTH: 'stream',
    T.SETPOINT: 'setpoint', T.WHEEL_TORQUE_CMD: 'stream', T.LATERAL_TORQUE_GS: 'stream',
    T.TURNTABLE_TORQUE_CMD: 'stream', T.FRICTION_STATE: 'stream', T.DIAGNOSTICS: 'diagnostics',
    T.COMMANDER_STATUS: 'stream', T.JOY: 'operator', T.CMD_VEL: 'operator',
    T.SETPOINT_IN: 'operator',
    T.ROBOT_DESCRIPTION: 'latched', T.TF: 'stream', T.TF_STATIC: 'latched', T.ODOM: 'stream',
    T.MARKERS: 'stream',
}


@dataclass(frozen=True)
class NodeSpec:
    """One process of the graph, as ``ros2 run <package> <executable>`` names it.

    :param name: node name (in namespace :data:`~unicycle_scenario.topics.NAMESPACE`)
    :param package: ROS package of the executable
    :param executable: executable name
    :param inputs: topics the node needs each step (lockstep: stamped t_k), in the order
        its core takes them; ``/diagnostics`` is implied for every node
    :param outputs: topics it publishes (besides ``/diagnostics``)
    :param role: the swappable role it fills (``''`` for a fixed node)
    :param participant: the time master waits for it at start-up and in the stall report
    :param external_inputs: topics it listens to that are published from outside the
        graph (operator inputs): never waited for, recorded as received
    """

    name: str
    package: str
    executable: str
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    role: str = ''
    participant: bool = True
    external_inputs: tuple[str, ...] = ()


#: Implementations of each swappable role, by name.
ROLES: dict[str, dict[str, NodeSpec]] = {
    'time_source': {
        'plant': NodeSpec('plant', 'unicycle_plant', 'plant',
                          inputs=(T.WHEEL_TORQUE_CMD, T.TURNTABLE_TORQUE_CMD),
                          outputs=(T.CLOCK, T.IMU, T.JOINT_STATES, T.TRUTH),
                          role='time_source', participant=False),
    },
    'commander': {
        'scenario': NodeSpec('commander', 'unicycle_teleop', 'commander',
                             inputs=(T.CLOCK, T.IMU, T.JOINT_STATES),
                             outputs=(T.SETPOINT, T.COMMANDER_STATUS),
                             role='commander', external_inputs=T.OPERATOR_INPUTS),
    },
}

#: The nodes every graph has (computation order of one step).
FIXED_NODES: tuple[NodeSpec, ...] = (
    NodeSpec('longitudinal_controller', 'unicycle_control', 'longitudinal_controller',
             inputs=(T.IMU, T.JOINT_STATES, T.SETPOINT), outputs=(T.WHEEL_TORQUE_CMD,)),
    NodeSpec('lateral_controller', 'unicycle_control', 'lateral_controller',
             inputs=(T.IMU, T.JOINT_STATES, T.SETPOINT), outputs=(T.LATERAL_TORQUE_GS,)),
    NodeSpec('friction_compensator', 'unicycle_friction', 'friction_compensator',
             inputs=(T.IMU, T.JOINT_STATES, T.LATERAL_TORQUE_GS),
             outputs=(T.TURNTABLE_TORQUE_CMD, T.FRICTION_STATE)),
)

#: Nodes that watch the step's messages and publish what they derive, off the step path:
#: nobody in the step waits for their outputs (the in-process runner does not call them;
#: its bags carry their messages, built by the same code).  ``robot_state``: the robot
#: seen -- URDF, frames, dead reckoning, markers (``unicycle_viz``, docs/design.md).
OBSERVERS: tuple[NodeSpec, ...] = (
    NodeSpec('robot_state', 'unicycle_viz', 'robot_state',
             inputs=(T.IMU, T.JOINT_STATES, T.SETPOINT, T.TRUTH), outputs=T.VIEW_TOPICS),
)

#: The recorder: subscribes to every topic of the graph (:meth:`Graph.recorded_topics`).
RECORDER = NodeSpec('recorder', 'unicycle_bag', 'recorder')

#: The live viewer: serves every topic of the graph on a Foxglove WebSocket server.  Not
#: a participant and no step input: nothing waits for it, it publishes nothing.
VIEWER = NodeSpec('viewer', 'unicycle_bag', 'viewer', participant=False)


@dataclass(frozen=True)
class Graph:
    """One concrete graph: a time source, a commander, the fixed nodes, maybe a recorder.

    :param time_source: the node that owns time (publishes ``/clock``, waits for the
        commands)
    :param commander: the setpoint source
    :param nodes: the fixed computing nodes, in the order of one step's data flow
    :param record: whether the recorder is part of the graph
    :param observers: nodes off the step path (:data:`OBSERVERS`)
    :param view: whether the live viewer is part of the graph
    """

    time_source: NodeSpec
    commander: NodeSpec
    nodes: tuple[NodeSpec, ...] = FIXED_NODES
    record: bool = True
    observers: tuple[NodeSpec, ...] = OBSERVERS
    view: bool = False

    # ------------------------------------------------------------------ node lists
    @property
    def computing(self) -> tuple[NodeSpec, ...]:
        """Commander and fixed nodes: what runs between two steps of the time source."""
        return (self.commander, *self.nodes)

    @property
    def all_nodes(self) -> tuple[NodeSpec, ...]:
        """Every node, the recorder (when recording), the observers and the viewer (when
        viewing) included."""
        return (*((RECORDER,) if self.record else ()), *((VIEWER,) if self.view else ()),
                *self.computing, *self.observers, self.time_source)

    @property
    def start_order(self) -> tuple[NodeSpec, ...]:
        """Processes in start order: the recorder first (it must see step 0), the time
        source last (it starts the clock once the others are up)."""
        return self.all_nodes

    def node(self, name: str) -> NodeSpec:
        """The node called ``name``.

        :raises KeyError: naming the known nodes
        """
        for spec in self.all_nodes:
            if spec.name == name:
                return spec
        raise KeyError(f'no node {name!r} in the graph; nodes: '
                       f'{", ".join(n.name for n in self.all_nodes)}')

    def names(self) -> list[str]:
        """Names of every node (start order)."""
        return [n.name for n in self.all_nodes]

    def participants(self) -> list[str]:
        """Nodes the time master waits for before step 0 (everyone but itself)."""
        return [n.name for n in self.all_nodes if n is not self.time_source and
                (n.participant or n is RECORDER)]

    # ------------------------------------------------------------------ topics
    def step_inputs(self) -> tuple[str, ...]:
        """Topics the time source waits for each lockstep step (the torque commands)."""
        return self.time_source.inputs

    def publishers(self, topic: str) -> list[str]:
        """Nodes that publish ``topic``."""
        return [n.name for n in self.all_nodes if topic in n.outputs]

    def guarded_topics(self) -> dict[str, tuple[str, ...]]:
        """``topic -> the nodes that publish it`` for every topic some node takes as an
        input (``/clock``, sensors, setpoint, commands): no other publisher may appear on
        them (:class:`unicycle_lockstep.master_watch.PublisherGuard`).  The operator
        inputs (``external_inputs``) are open to anyone and not guarded."""
        out: dict[str, tuple[str, ...]] = {}
        for spec in self.all_nodes:
            for topic in spec.inputs:
                out.setdefault(topic, tuple(self.publishers(topic)))
        return out

    def topics(self) -> list[str]:
        """Every topic of the graph, ``/diagnostics`` included, in a stable order (the
        time source's outputs, then each node's, in data-flow order, the observers', then
        the external inputs)."""
        out: list[str] = []
        for spec in (self.time_source, *self.computing, *self.observers):
            for topic in spec.outputs:
                if topic not in out:
                    out.append(topic)
        out.append(T.DIAGNOSTICS)
        for spec in self.computing:
            for topic in spec.external_inputs:
                if topic not in out:
                    out.append(topic)
        return out

    def external_inputs(self) -> list[str]:
        """Topics published from outside the graph (operator inputs)."""
        return [t for spec in self.computing for t in spec.external_inputs]

    def recorded_topics(self) -> list[tuple[str, str, str]]:
        """``(topic, type, qos class)`` of every topic the recorder subscribes to."""
        return [(t, T.TOPIC_TYPES[t], QOS_CLASS[t]) for t in self.topics()]

    def check(self) -> None:
        """Every input has a publisher and every topic a type.

        :raises ValueError: naming the node and the topic without a publisher
        """
        outputs = {t for n in self.all_nodes for t in n.outputs}
        for spec in self.all_nodes:
            for topic in spec.inputs:
                if topic not in outputs:
                    raise ValueError(f'node {spec.name}: input {topic} has no publisher')
        for topic in self.topics():
            if topic not in T.TOPIC_TYPES or topic not in QOS_CLASS:
                raise ValueError(f'topic {topic}: no type or QoS class in unicycle_scenario')

    def expected_endpoints(self, names: Iterable[str] | None = None, mode: str = 'lockstep'
                           ) -> dict[str, tuple[int, int]]:
        """``topic -> (publishers, subscribers)`` the graph has once the nodes ``names``
        (default: all) are up: what the time master waits for before step 0, so that no
        node (the recorder included) misses the first steps to a late DDS match.

        ``/diagnostics`` is left out (every node has it).  ``/clock`` counts in both modes:
        the commander follows the time master's steps in realtime too.

        :param names: the nodes that take part (others are not counted)
        :param mode: ``lockstep`` or ``realtime``
        """
        chosen = set(self.names() if names is None else names)
        nodes = [n for n in self.all_nodes if n.name in chosen]
        recording = RECORDER in nodes
        out: dict[str, tuple[int, int]] = {}
        for topic in self.topics():
            if topic == T.DIAGNOSTICS:
                continue
            pubs = sum(topic in n.outputs for n in nodes)
            subs = sum(topic in n.inputs or topic in n.external_inputs for n in nodes) \
                + int(recording)
            if pubs or subs:
                out[topic] = (pubs, subs)
        return out

    def expected_matches(self, names: Iterable[str] | None = None, mode: str = 'lockstep'
                         ) -> dict[str, dict[tuple[str, str], int]]:
        """What each node's own DDS endpoints must have matched before step 0:
        ``node -> {('pub', topic): subscribers, ('sub', topic): publishers}``.

        Every edge of the topology is checked at both ends -- the writer has matched the
        reader and the reader the writer -- so no first message is lost to a late match
        (:mod:`unicycle_lockstep.readiness`).  Counts from :meth:`expected_endpoints`; the
        recorder subscribes to every topic that has a publisher among ``names``.

        :param names: the nodes that take part (default: all)
        :param mode: ``lockstep`` or ``realtime``
        """
        chosen = set(self.names() if names is None else names)
        counts = self.expected_endpoints(chosen, mode)
        out: dict[str, dict[tuple[str, str], int]] = {}
        for spec in self.all_nodes:
            if spec.name not in chosen:
                continue
            need: dict[tuple[str, str], int] = {}
            for topic in spec.outputs:
                if counts.get(topic, (0, 0))[1]:
                    need[('pub', topic)] = counts[topic][1]
            ins = [t for t, (pubs, _subs) in counts.items() if pubs] \
                if spec is RECORDER else spec.inputs
            for topic in ins:
                if counts.get(topic, (0, 0))[0]:
                    need[('sub', topic)] = counts[topic][0]
            out[spec.name] = need
        return out

    def compute_order(self) -> tuple[NodeSpec, ...]:
        """The computing nodes sorted so that each comes after the publishers of its
        inputs (the time source's outputs are available first): the in-process runner's
        call order."""
        done = set(self.time_source.outputs)
        todo = list(self.computing)
        order: list[NodeSpec] = []
        while todo:
            ready = [n for n in todo if all(t in done for t in n.inputs)]
            if not ready:
                raise ValueError('cycle in the graph among '
                                 f'{", ".join(n.name for n in todo)}')
            for n in ready:
                order.append(n)
                done.update(n.outputs)
                todo.remove(n)
        return tuple(order)


def build_graph(commander: str = 'scenario', time_source: str = 'plant',
                record: bool = True, extra: Iterable[NodeSpec] = (),
                observe: bool = True, view: bool = False) -> Graph:
    """The graph with the chosen implementation of each role.

    :param commander: one of ``ROLES['commander']``
    :param time_source: one of ``ROLES['time_source']``
    :param record: include the recorder
    :param extra: further computing nodes (after the fixed ones)
    :param observe: include the observers (:data:`OBSERVERS`: the robot view); without
        them, record only with a ``recorder.topics`` list (the recorder's default is
        :data:`DEFAULT_GRAPH`'s topics, and it waits for a publisher of each)
    :param view: include the live viewer
    :raises ValueError: for an unknown implementation, naming the known ones
    """
    chosen = {'commander': commander, 'time_source': time_source}
    specs: dict[str, NodeSpec] = {}
    for role, impl in chosen.items():
        if impl not in ROLES[role]:
            raise ValueError(f'{role} = {impl!r}: expected one of {", ".join(ROLES[role])}')
        specs[role] = ROLES[role][impl]
    graph = Graph(specs['time_source'], specs['commander'], (*FIXED_NODES, *extra), record,
                  OBSERVERS if observe else (), view)
    graph.check()
    return graph


#: The graph of ``make run``: plant, scenario commander, controllers, compensator, recorder.
DEFAULT_GRAPH = build_graph()
