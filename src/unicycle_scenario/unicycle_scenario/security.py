"""The graph's SROS2 access-control policy, generated from the topology.

Without DDS security any participant on the ROS domain may publish on the graph's topics:
the time master can only detect it and stop the run (docs/design.md#security).  With
SROS2 on a DDS that has the security plug-ins, each node runs in its own enclave
``/unicycle/<node>`` whose signed permissions allow exactly what the topology says it
publishes and subscribes to; a peer without them is not admitted to the domain, and a
node of the graph cannot publish on another's topic.

:func:`policy_xml` writes the policy in SROS2's format (``<policy version="0.2.0">``,
one ``<context>`` per node, design.ros2.org "ROS 2 Access Control Policies"), which
``ros2 security generate_artifacts -k <keystore> -p <policy>`` turns into each enclave's
keys, governance and signed ``permissions.xml``.  Topic names are fully qualified.  What
each node's permissions hold, beyond its :class:`~unicycle_scenario.graph.NodeSpec`
inputs and outputs: ``/diagnostics``, ``/rosout`` and ``/parameter_events`` (published
by every node), the parameter and type-description services (every node answers them),
``/clock`` (subscribed by every node but the time source, which publishes it) and, for
the time source, ``/diagnostics`` and ``setpoint`` (its time master's liveness watch);
the recorder subscribes to every topic it records.

``python -m unicycle_scenario.security [OUT]`` writes it (default: stdout).  No ROS import.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable

from . import topics as T
from .graph import DEFAULT_GRAPH, RECORDER, Graph, NodeSpec

__all__ = ['POLICY_VERSION', 'NODE_SERVICES', 'enclave', 'node_topics', 'policy_xml', 'main']

#: the SROS2 policy format this module writes
POLICY_VERSION = '0.2.0'
#: services every rclpy node answers (parameters; Jazzy's type descriptions)
NODE_SERVICES = ('describe_parameters', 'get_parameter_types', 'get_parameters',
                 'list_parameters', 'set_parameters', 'set_parameters_atomically',
                 'get_type_description')
#: topics every node publishes besides its outputs
_EVERY_NODE_PUBLISHES = (T.DIAGNOSTICS, '/rosout', '/parameter_events')


def _fq(topic: str) -> str:
    """A topic of :mod:`unicycle_scenario.topics`, fully qualified."""
    return topic if topic.startswith('/') else f'{T.NAMESPACE}/{topic}'


def enclave(spec: NodeSpec) -> str:
    """The node's SROS2 enclave (``--ros-args --enclave <it>``)."""
    return f'{T.NAMESPACE}/{spec.name}'


def node_topics(graph: Graph, spec: NodeSpec) -> tuple[list[str], list[str]]:
    """``(publish, subscribe)``: the fully qualified topics ``spec`` may use, sorted."""
    pub = {*spec.outputs, *_EVERY_NODE_PUBLISHES}
    sub = {*spec.inputs, *spec.external_inputs}
    if spec is graph.time_source:
        sub |= {T.DIAGNOSTICS, T.SETPOINT}
    else:
        sub.add(T.CLOCK)
    if spec is RECORDER:
        sub |= {t for t, _type, _qos in graph.recorded_topics()}
    return sorted(_fq(t) for t in pub), sorted(_fq(t) for t in sub)


def _topics(parent: ET.Element, kind: str, names: Iterable[str]) -> None:
    el = ET.SubElement(parent, 'topics', {kind: 'ALLOW'})
    for name in names:
        ET.SubElement(el, 'topic').text = name


def policy_xml(graph: Graph = DEFAULT_GRAPH) -> str:
    """The SROS2 policy of ``graph``: one enclave per node (see the module docstring)."""
    policy = ET.Element('policy', {'version': POLICY_VERSION})
    contexts = ET.SubElement(policy, 'contexts')
    for spec in graph.all_nodes:
        context = ET.SubElement(contexts, 'context', {'path': enclave(spec)})
        profiles = ET.SubElement(context, 'profiles')
        profile = ET.SubElement(profiles, 'profile', {'ns': T.NAMESPACE, 'node': spec.name})
        pub, sub = node_topics(graph, spec)
        _topics(profile, 'publish', pub)
        _topics(profile, 'subscribe', sub)
        services = ET.SubElement(profile, 'services', {'reply': 'ALLOW'})
        for name in NODE_SERVICES:
            ET.SubElement(services, 'service').text = f'~{name}'
    ET.indent(policy)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(policy, 'unicode') + '\n'


def main(argv: list[str] | None = None) -> int:
    """Write the default graph's policy to ``argv[0]`` (default: stdout)."""
    args = sys.argv[1:] if argv is None else argv
    text = policy_xml()
    if args:
        with open(args[0], 'w', encoding='utf-8') as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
