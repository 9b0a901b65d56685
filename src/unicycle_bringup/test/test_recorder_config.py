"""Recorder configuration: topic entries, run metadata, scalar parameters."""

from __future__ import annotations

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_bringup.recorder_config import (RecorderParams, parse_run_info,
                                              parse_topic_entry, run_metadata)


def test_topic_entries():
    e = parse_topic_entry('truth:unicycle_msgs/msg/PlantTruth')
    assert (e.name, e.type) == ('truth', 'unicycle_msgs/msg/PlantTruth')
    assert (e.qos.reliability, e.qos.durability, e.qos.depth) == ('reliable', 'volatile', 100)
    e = parse_topic_entry('setpoint:unicycle_msgs/Setpoint:transient_local')
    assert e.type == 'unicycle_msgs/msg/Setpoint'
    assert (e.qos.durability, e.qos.depth) == ('transient_local', 100)
    e = parse_topic_entry('/diagnostics:diagnostic_msgs/msg/DiagnosticArray:best_effort,depth=5')
    assert (e.name, e.qos.reliability, e.qos.depth) == ('/diagnostics', 'best_effort', 5)


@pytest.mark.parametrize('entry,part', [
    ('truth', 'expected "name:pkg/msg/Type"'),
    ('truth:Plant Truth', 'not a message type'),
    ('truth:unicycle_msgs/msg/PlantTruth:latched', "unknown QoS setting 'latched'"),
    ('truth:unicycle_msgs/msg/PlantTruth:depth=0', 'depth must be'),
])
def test_bad_topic_entries_name_the_parameter(entry, part):
    with pytest.raises(ConfigError) as err:
        parse_topic_entry(entry)
    assert 'recorder.topics' in str(err.value) and part in str(err.value)


def test_run_info_and_metadata_embed_exact_text(tmp_path):
    assert parse_run_info(['seed=1', 'note=a=b']) == {'seed': '1', 'note': 'a=b'}
    with pytest.raises(ConfigError, match='recorder.run_info'):
        parse_run_info(['noequals'])
    f = tmp_path / 'params.yaml'
    text = '# comment kept\n/**:\n  ros__parameters: {a: 1}\n'
    f.write_text(text)
    meta = run_metadata([f], {'seed': '7'}, ['/unicycle/truth x'])
    assert meta[f'file:{f.resolve()}'] == text
    assert meta['files'] == str(f.resolve()) and meta['seed'] == '7'
    assert 'created_utc' in meta and 'git_describe' in meta
    with pytest.raises(ConfigError, match='missing.yaml'):
        run_metadata([tmp_path / 'missing.yaml'])


def test_scalar_parameters_are_validated():
    p = RecorderParams.from_mapping({'output_dir': '/tmp/x'}, 'recorder')
    assert (p.chunk_size, p.reorder_window, p.compression) == (32768, 1.0, 'zstd')
    with pytest.raises(ParameterError, match='recorder.chunk_size'):
        RecorderParams.from_mapping({'output_dir': '/x', 'chunk_size': 10}, 'recorder')
    with pytest.raises(ParameterError, match='recorder.output_dir'):
        RecorderParams.from_mapping({}, 'recorder')
    with pytest.raises(ParameterError, match='compression'):
        RecorderParams.from_mapping({'output_dir': '/x', 'compression': 'gzip'}, 'recorder')
