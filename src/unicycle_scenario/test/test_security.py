"""The SROS2 policy generated from the topology: what each enclave may publish is what
the graph says it publishes, and nobody else may publish a guarded topic."""

import xml.etree.ElementTree as ET

from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, RECORDER
from unicycle_scenario.security import NODE_SERVICES, POLICY_VERSION, main, policy_xml

NS = T.NAMESPACE


def _profiles(text):
    root = ET.fromstring(text)
    assert root.tag == 'policy' and root.get('version') == POLICY_VERSION
    out = {}
    for context in root.find('contexts'):
        (profile,) = context.find('profiles')
        assert context.get('path') == f'{NS}/{profile.get("node")}'
        assert profile.get('ns') == NS
        rules = {}
        for el in profile:
            kind = next(iter(el.attrib))
            assert el.get(kind) == 'ALLOW'
            rules[(el.tag, kind)] = [c.text for c in el]
        out[profile.get('node')] = rules
    return out


def test_one_enclave_per_node_publishing_exactly_its_outputs():
    profiles = _profiles(policy_xml())
    assert sorted(profiles) == sorted(DEFAULT_GRAPH.names())
    for spec in DEFAULT_GRAPH.all_nodes:
        pub = profiles[spec.name][('topics', 'publish')]
        fq = {t if t.startswith('/') else f'{NS}/{t}' for t in spec.outputs}
        assert set(pub) == fq | {'/diagnostics', '/rosout', '/parameter_events'}, spec.name
        assert profiles[spec.name][('services', 'reply')] == [f'~{s}' for s in NODE_SERVICES]


def test_only_the_topology_s_publishers_may_publish_a_guarded_topic():
    profiles = _profiles(policy_xml())
    for topic, nodes in DEFAULT_GRAPH.guarded_topics().items():
        fq = topic if topic.startswith('/') else f'{NS}/{topic}'
        allowed = sorted(n for n, r in profiles.items() if fq in r[('topics', 'publish')])
        assert allowed == sorted(nodes), topic
    wheel = f'{NS}/{T.WHEEL_TORQUE_CMD}'
    assert [n for n, r in profiles.items() if wheel in r[('topics', 'publish')]] == \
        ['longitudinal_controller']
    # the operator inputs are the commander's to read, nobody's in the graph to write
    for topic in T.OPERATOR_INPUTS:
        assert not any(f'{NS}/{topic}' in r[('topics', 'publish')] for r in profiles.values())


def test_every_node_may_subscribe_to_its_inputs_and_the_recorder_to_everything():
    profiles = _profiles(policy_xml())
    for spec in DEFAULT_GRAPH.all_nodes:
        sub = set(profiles[spec.name][('topics', 'subscribe')])
        need = {t if t.startswith('/') else f'{NS}/{t}' for t in
                (*spec.inputs, *spec.external_inputs)}
        assert need <= sub, (spec.name, need - sub)
        assert ('/clock' in sub) == (spec is not DEFAULT_GRAPH.time_source)
    recorded = {t if t.startswith('/') else f'{NS}/{t}'
                for t, _ty, _q in DEFAULT_GRAPH.recorded_topics()}
    assert recorded <= set(profiles[RECORDER.name][('topics', 'subscribe')])
    plant = set(profiles['plant'][('topics', 'subscribe')])
    assert {'/diagnostics', f'{NS}/{T.SETPOINT}'} <= plant        # the time master's watch


def test_the_command_line_writes_the_same_policy(tmp_path, capsys):
    assert main([str(tmp_path / 'policy.xml')]) == 0
    assert (tmp_path / 'policy.xml').read_text() == policy_xml()
    assert main([]) == 0 and capsys.readouterr().out == policy_xml()
