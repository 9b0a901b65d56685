"""``make run`` refuses a bad argument or parameter before anything starts: status 2, the
argument (or the file the user wrote) and the node named, no run directory left.

Each refusal here is met before a process starts; a check that let the run go ahead would
start the graph (and fail these tests by its status or by the run directory it leaves).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_bringup import run_cli
from unicycle_model.config import ConfigError

#: the largest ROS_DOMAIN_ID (the RTPS port of domain 233 is beyond 65535)
DOMAIN_ID_MAX = 232

SCENARIO = """
name: checked
description: a scenario with a parameters section
duration: 2.0
seed: 1
initial: {wheel_speed: 3.3}
setpoints: []
criteria: {no_fall: true}
parameters:
  NODE:
    KEY: VALUE
"""


def _scenario(node: str, key: str, value: str) -> str:
    return SCENARIO.replace('NODE', node).replace('KEY', key).replace('VALUE', value)


def _run(argv: list[str], runs: Path, capsys) -> tuple[int, str]:
    code = run_cli.main([*argv, '--runs-dir', str(runs)])
    return code, capsys.readouterr().err


def _left(runs: Path) -> list[str]:
    return sorted(p.name for p in runs.iterdir()) if runs.exists() else []


@pytest.mark.parametrize(('argv', 'named'), [
    (['--domain-id', '300'], ['--domain-id = 300', f'[0, {DOMAIN_ID_MAX}]']),
    (['--domain-id', '-1'], ['--domain-id = -1', f'[0, {DOMAIN_ID_MAX}]']),
    (['--domain-id', '233'], ['--domain-id = 233']),
    (['--pace', '-1'], ['--pace', 'node plant', 'graph.pace = -1.0', '[0.0, 100.0]']),
    (['--pace', 'nan'], ['--pace', 'node plant', 'graph.pace = nan', 'not finite']),
    (['--pace', 'inf'], ['--pace', 'graph.pace = inf', 'not finite']),
    (['--pace', '1000'], ['--pace', 'graph.pace = 1000.0', '[0.0, 100.0]']),
])
def test_a_bad_argument_is_refused_before_anything_starts(argv, named, tmp_path, capsys):
    runs = tmp_path / 'runs'
    code, err = _run(['--scenario', 'straight', *argv], runs, capsys)
    assert code == 2, err
    for text in named:
        assert text in err, (text, err)
    assert _left(runs) == [], 'a refused run leaves no run directory'


@pytest.mark.parametrize('value', ['300', '-1', 'zero'])
def test_a_bad_ros_domain_id_in_the_environment_is_refused(value, tmp_path, capsys,
                                                           monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', value)
    runs = tmp_path / 'runs'
    code, err = _run(['--scenario', 'straight'], runs, capsys)
    assert code == 2 and '$ROS_DOMAIN_ID = ' in err and value in err, err
    assert _left(runs) == []


def test_a_runs_dir_that_cannot_hold_runs_is_refused(tmp_path, capsys):
    not_a_dir = tmp_path / 'file'
    not_a_dir.write_text('x')
    code, err = _run(['--scenario', 'straight', '--domain-id', '46'], not_a_dir, capsys)
    assert code == 2 and '--runs-dir' in err and 'not a directory' in err, err
    assert not_a_dir.read_text() == 'x'


def test_domain_id_accepts_the_whole_range_and_names_its_source():
    from unicycle_bringup.arguments import DOMAIN_ID_MAX as largest
    from unicycle_bringup.arguments import domain_id

    assert largest == DOMAIN_ID_MAX
    assert domain_id('0', 'x') == 0 and domain_id(DOMAIN_ID_MAX, 'x') == DOMAIN_ID_MAX == 232
    with pytest.raises(ConfigError, match=r'\$ROS_DOMAIN_ID = 233 is out of range \[0, 232\]'):
        domain_id(' 233 ', '$ROS_DOMAIN_ID')


def test_a_scenario_parameter_out_of_range_names_the_scenario_file_and_the_node(tmp_path,
                                                                                capsys):
    path = tmp_path / 'checked.yaml'
    path.write_text(_scenario('plant', 'plant.fall_angle', '100.0'))
    runs = tmp_path / 'runs'
    code, err = _run(['--scenario', str(path)], runs, capsys)
    assert code == 2, err
    assert f'scenario {path}: node plant: plant.fall_angle = 100.0 is out of range' in err, err
    assert 'unicycle-check-' not in err and 'run_params.yaml' not in err, err
    assert _left(runs) == []


def test_a_parameter_given_to_the_wrong_node_names_the_node_it_belongs_to(tmp_path, capsys):
    path = tmp_path / 'checked.yaml'
    path.write_text(_scenario('plant', 'lateral.law', 'lqr_schedule'))
    runs = tmp_path / 'runs'
    code, err = _run(['--scenario', str(path)], runs, capsys)
    assert code == 2, err
    assert str(path) in err and 'parameters.plant: unknown parameter(s) lateral.law' in err
    assert 'lateral.law is a parameter of lateral_controller: ' \
           'parameters.lateral_controller.lateral.law' in err, err
    assert _left(runs) == []


def test_ctrl_c_while_the_runner_loads_its_modules_is_a_clean_interruption(tmp_path):
    """A SIGINT during the second of imports before ``main`` (here: raised by a stand-in
    ``yaml`` module, which the runner's imports load) ends the runner as SIGINT does
    (status 130 to the shell), with one line and no traceback."""
    import os
    import subprocess
    import sys

    (tmp_path / 'yaml.py').write_text('raise KeyboardInterrupt\n', encoding='utf-8')
    env = {**os.environ,
           'PYTHONPATH': os.pathsep.join([str(tmp_path), os.environ.get('PYTHONPATH', '')])}
    proc = subprocess.run([sys.executable, '-m', 'unicycle_bringup.run_cli'], env=env,
                          capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == -2, (proc.returncode, proc.stderr)      # killed by SIGINT
    assert 'Traceback' not in proc.stderr, proc.stderr
    assert 'run: interrupted while starting; exit status 130' in proc.stderr, proc.stderr
