"""A campaign factor out of a node's parameter range is refused before any run starts:
status 2, naming the campaign file, the factor, the value, the node and the range; no
results file (every value of a grid or choice, both bounds of a uniform draw)."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_experiments import campaign_cli

CAMPAIGN = """
name: checked
base: straight
seed: 1
runs: 4
factors:
  - {name: speed, target: initial.wheel_speed, uniform: [2.0, 3.0]}
  - {name: fa, target: parameters.plant.plant.fall_angle, LEVELS}
"""


@pytest.mark.parametrize(('levels', 'bad'), [
    ('grid: [0.3, 100]', '100'),                   # the fall_angle: 100 [rad]
    ('choice: [0.3, 0.35, -1.0]', '-1.0'),
    ('uniform: [0.3, 2.0]', '2.0'),                # the upper bound of a uniform draw
    ('value: 0.0', '0.0'),
])
def test_a_factor_value_out_of_a_node_s_range_is_refused_before_any_run(levels, bad,
                                                                        tmp_path, capsys):
    path = tmp_path / 'checked.yaml'
    path.write_text(CAMPAIGN.replace('LEVELS', levels), encoding='utf-8')
    out = tmp_path / 'out'
    code = campaign_cli.main([str(path), '--out', str(out), '--workers', '1', '--limit', '1',
                              '--no-plots'])
    err = capsys.readouterr().err
    assert code == 2, err
    assert f'{path}: factors[1] (fa = {bad}, target parameters.plant.plant.fall_angle): ' \
           f'node plant: plant.fall_angle = {float(bad)!r} is out of range [0.05, 1.5] rad' \
           in err, err
    assert not (out / campaign_cli.RESULTS).exists()


def test_a_campaign_of_values_in_range_passes_the_check(tmp_path):
    from unicycle_scenario.campaign import load_campaign
    from unicycle_scenario.locate import default_params_files

    path = tmp_path / 'checked.yaml'
    path.write_text(CAMPAIGN.replace('LEVELS', 'grid: [0.3, 0.35]'), encoding='utf-8')
    campaign_cli.check_factor_params(load_campaign(path), default_params_files())


@pytest.mark.parametrize('name', ['initial_roll', 'parking_lot', 'push_envelope',
                                  'surface_transitions'])
def test_the_shipped_campaigns_pass_the_check(name):
    from unicycle_scenario.campaign import find_campaign, load_campaign
    from unicycle_scenario.locate import default_params_files

    campaign_cli.check_factor_params(load_campaign(find_campaign(name)), default_params_files())


def test_the_refusal_stands_on_resume(tmp_path, capsys):
    path = tmp_path / 'checked.yaml'
    path.write_text(CAMPAIGN.replace('LEVELS', 'grid: [0.3, 100]'), encoding='utf-8')
    out = tmp_path / 'out'
    for extra in ([], ['--resume']):
        assert campaign_cli.main([str(path), '--out', str(out), *extra]) == 2
    assert 'factors[1]' in capsys.readouterr().err
    assert not Path(out / campaign_cli.RESULTS).exists()
