"""Message definitions from the ament index, in the rosbag2 ros2msg layout."""

from __future__ import annotations

import pytest

from unicycle_bag.msg_definitions import (
    SEPARATOR,
    MessageDefinitionError,
    field_types,
    message_definition,
    normalize_type,
    starts_with_stamp,
    type_description_hash,
)


def sections(text: str) -> list[str]:
    return [line[len('MSG: '):] for line in text.splitlines() if line.startswith('MSG: ')]


def test_imu_definition_holds_every_dependency_once():
    text = message_definition('sensor_msgs/msg/Imu')
    assert text.startswith('# This is a message to hold data from an IMU')
    deps = sections(text)
    assert sorted(deps) == ['builtin_interfaces/Time', 'geometry_msgs/Quaternion',
                            'geometry_msgs/Vector3', 'std_msgs/Header']
    assert text.count(SEPARATOR + '\nMSG: ') == 4 and len(SEPARATOR) == 80


def test_same_package_references_resolve():
    # geometry_msgs/Pose says "Point position": a type of its own package
    assert sorted(sections(message_definition('geometry_msgs/Pose'))) == [
        'geometry_msgs/Point', 'geometry_msgs/Quaternion']


def test_project_messages_resolve_and_parse_with_both_readers():
    from mcap_ros2._dynamic import generate_dynamic
    from rosbags.typesys import get_types_from_msg

    for name in ('PlantTruth', 'Setpoint', 'TorqueCommand', 'FrictionState'):
        full = f'unicycle_msgs/msg/{name}'
        text = message_definition(full)
        types = get_types_from_msg(text, full)
        assert full in types and 'std_msgs/msg/Header' in types
        decoders = generate_dynamic(full, text)
        assert full in decoders or f'unicycle_msgs/{name}' in decoders
        assert type_description_hash(full).startswith('RIHS01_')


def test_field_types_skip_constants_and_handle_arrays():
    text = ('# comment\nint8 MODE_A=1\nstring NAME = "x"\nfloat64[9] cov # c\n'
            'string<=8 short\nPoint[] points\nstd_msgs/Header header\nfloat64 x 0.5\n')
    assert field_types(text, 'geometry_msgs') == [
        'float64', 'string', 'geometry_msgs/msg/Point', 'std_msgs/msg/Header', 'float64']


def test_stamps_and_names():
    for t in ('sensor_msgs/msg/Imu', 'sensor_msgs/JointState', 'rosgraph_msgs/msg/Clock',
              'diagnostic_msgs/msg/DiagnosticArray', 'unicycle_msgs/msg/PlantTruth'):
        assert starts_with_stamp(t), t
    assert not starts_with_stamp('geometry_msgs/msg/Pose')
    assert normalize_type('a_b/C') == 'a_b/msg/C'
    with pytest.raises(MessageDefinitionError):
        normalize_type('not a type')
    with pytest.raises(MessageDefinitionError, match='no definition'):
        message_definition('nosuch_msgs/msg/Thing')


def test_sequences_of_stamped_messages_are_told_apart():
    """/tf and markers: a sequence whose elements start with a header (their first
    element's stamp is the log time); a leading header is the other rule."""
    from unicycle_bag.msg_definitions import starts_with_stamped_sequence
    for t in ('tf2_msgs/msg/TFMessage', 'visualization_msgs/msg/MarkerArray'):
        assert starts_with_stamped_sequence(t) and not starts_with_stamp(t), t
    for t in ('sensor_msgs/msg/Imu', 'std_msgs/msg/String', 'rosgraph_msgs/msg/Clock',
              'sensor_msgs/msg/Joy'):
        assert not starts_with_stamped_sequence(t), t
