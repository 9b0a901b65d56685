"""Surfaces, tire pressure and the ground map: lookup, transition timing, scaling, errors."""

from __future__ import annotations

import math

import pytest

from unicycle_model.config import ConfigError
from unicycle_model.environment import (
    NOMINAL_TIRE_PRESSURE,
    SURFACE_PRESETS,
    SURFACES,
    Environment,
    Region,
    SurfaceSwitch,
    parse_disturbances,
    parse_ground_map,
    parse_surface_switches,
    pressure_factor,
)
from unicycle_model.paramset import ParameterError
from unicycle_plant.plant import Plant, PlantOptions
from unicycle_plant.surfaces import GroundMap

#: the five surfaces of ch 5
THESIS_SURFACES = {'tile', 'rubber_mat', 'dry_asphalt', 'wet_asphalt', 'pebbled_paving'}


def test_presets_cover_the_thesis_surfaces_and_tile_is_unchanged():
    assert set(SURFACES) == THESIS_SURFACES
    assert SURFACE_PRESETS['tile'].friction_scale == 1.0       # robot.tire = tile, 55 psi
    assert pressure_factor(NOMINAL_TIRE_PRESSURE) == 1.0
    # the mat is the largest change (the thesis's hard transition), wet asphalt the lowest
    scales = {n: p.friction_scale for n, p in SURFACE_PRESETS.items()}
    assert max(scales, key=scales.get) == 'rubber_mat'
    assert min(scales, key=scales.get) == 'wet_asphalt'
    assert all(0.0 < p.rolling_resistance < 0.05 for p in SURFACE_PRESETS.values())


def test_pressure_factor_follows_contact_patch():
    # patch area N/p: radius ~ p^-1/2
    assert pressure_factor(55.0 / 4.0) == pytest.approx(2.0)
    assert pressure_factor(110.0) == pytest.approx(math.sqrt(0.5))
    with pytest.raises(ParameterError, match='tire pressure'):
        pressure_factor(0.0)


def test_region_lookup_first_match_half_planes_and_boundaries():
    regions = parse_ground_map('[{surface: rubber_mat, x_min: 5.0}, '
                               '{surface: dry_asphalt, x_min: 0, x_max: 10, y_min: -1, '
                               'y_max: 1}]')
    gm = GroundMap('tile', regions)
    assert gm.surface_at(-1.0, 0.0, 0.0) == 'tile'
    assert gm.surface_at(0.0, 0.0, 0.0) == 'dry_asphalt'          # x_min inclusive
    assert gm.surface_at(4.999, 0.99, 0.0) == 'dry_asphalt'
    assert gm.surface_at(2.0, 1.0, 0.0) == 'tile'                  # y_max exclusive
    assert gm.surface_at(5.0, 0.0, 0.0) == 'rubber_mat'            # first match wins
    assert gm.surface_at(1e6, -1e6, 0.0) == 'rubber_mat'           # half plane
    assert regions[0] == Region('rubber_mat', x_min=5.0)


def test_switches_change_the_default_surface_only():
    gm = GroundMap('tile', (Region('rubber_mat', y_min=2.0),),
                   parse_surface_switches('[{t: 3.0, surface: wet_asphalt}, '
                                          '{t: 7.5, surface: pebbled_paving}]'))
    assert [gm.default_at(t) for t in (0.0, 2.999, 3.0, 7.4, 7.5, 100.0)] == [
        'tile', 'tile', 'wet_asphalt', 'wet_asphalt', 'pebbled_paving', 'pebbled_paving']
    assert gm.surface_at(0.0, 5.0, 5.0) == 'rubber_mat'
    assert gm.surface_at(0.0, 0.0, 5.0) == 'wet_asphalt'


@pytest.mark.parametrize('text, match', [
    ('[{surface: ice}]', r"ground_map\[0\].surface = 'ice' is not a surface"),
    ('[{surface: tile, x_min: 2, x_max: 1}]', r'x_min = 2.0 must be below x_max = 1.0'),
    ('[{surface: tile, z_min: 0}]', r'ground_map\[0\].z_min: unknown key'),
    ('[{x_min: 0}]', r'ground_map\[0\].surface: missing key'),
    ('[{surface: tile, x_min: .nan}]', r'x_min = nan: expected a finite number'),
    ('{surface: tile}', 'expected a YAML list'),
    ('[1, 2', 'not valid YAML'),
])
def test_ground_map_errors_name_the_entry(text, match):
    with pytest.raises(ParameterError, match=match):
        parse_ground_map(text, 'ground_map')


def test_switch_errors():
    with pytest.raises(ParameterError, match=r'switches\[1\].t = 1.0 s: times must increase'):
        parse_surface_switches([{'t': 2.0, 'surface': 'tile'}, {'t': 1.0, 'surface': 'tile'}],
                               'switches')
    with pytest.raises(ParameterError, match=r'switches\[0\].t = -1.0 is out of range'):
        parse_surface_switches([{'t': -1.0, 'surface': 'tile'}], 'switches')
    assert parse_surface_switches('') == () and parse_ground_map('null') == ()
    assert parse_surface_switches([{'t': 1, 'surface': 'tile'}]) == (SurfaceSwitch(1.0, 'tile'),)


def test_plant_param_errors_name_the_parameter(robot, plant_params, tmp_path):
    bad = tmp_path / 'env.yaml'
    bad.write_text('ground_map: [{surface: carpet}]\n')
    with pytest.raises(ConfigError, match=r'env\.yaml: ground_map\[0\].surface'):
        Plant(robot, plant_params.replace(environment_file=str(bad)), 0)
    with pytest.raises(ParameterError, match='tire_pressure = 5.0 is out of range'):
        plant_params.replace(tire_pressure=5.0)
    with pytest.raises(ParameterError, match="surface = 'ice' is not allowed"):
        plant_params.replace(surface='ice')


def _straight(robot, params, seconds: float, environment=None) -> tuple[Plant, list]:
    plant = Plant(robot, params, 0, environment=environment,
                  options=PlantOptions(prescribed_wheel_speed=True))
    out = [plant.truth()]
    for _ in range(int(round(seconds / plant.period_s))):
        plant.step(0.0, 0.0)
        out.append(plant.truth())
    return plant, out


def test_transition_met_where_and_when_the_contact_point_crosses(robot, quiet_params):
    """Rolling straight at Omega, the contact point reaches x0 at x0/(Omega r_w)."""
    omega, x0 = 3.0, 2.0
    params = quiet_params.replace(initial_wheel_speed=omega)
    env = Environment(ground_map=parse_ground_map('[{surface: rubber_mat, x_min: 2.0}]'))
    plant, truths = _straight(robot, params, 3.0, env)
    crossing = x0 / (omega * robot.wheel.radius)
    k = next(i for i, tr in enumerate(truths) if tr.surface == 'rubber_mat')
    assert truths[k - 1].x < x0 <= truths[k].x
    assert (k - 1) * plant.period_s < crossing <= k * plant.period_s
    assert all(tr.surface == 'tile' for tr in truths[:k])
    # the tire levels follow the mat's scale
    c_tile = robot.tire.coulomb_coefficient / omega
    assert plant._tire_law.sliding_level(omega) == pytest.approx(1.6 * c_tile)


def test_scripted_switch_at_its_time_and_pressure(robot, quiet_params):
    params = quiet_params.replace(tire_pressure=27.5)
    env = Environment(parse_surface_switches('[{t: 1.0, surface: wet_asphalt}]'))
    plant, truths = _straight(robot, params, 1.5, env)
    times = [i * plant.period_s for i in range(len(truths))]
    assert all(tr.surface == 'tile' for t, tr in zip(times, truths) if t < 1.0 - plant.period_s)
    assert all(tr.surface == 'wet_asphalt' for t, tr in zip(times, truths) if t >= 1.0)
    # 0.9 (wet asphalt) x sqrt(2) (half the pressure: sqrt(2) x the patch radius)
    omega = params.initial_wheel_speed
    assert plant._tire_law.sliding_level(omega) == pytest.approx(
        0.9 * math.sqrt(2.0) * robot.tire.coulomb_coefficient / omega)


def test_default_environment_keeps_tile(robot, plant_params):
    plant = Plant(robot, plant_params, 3)
    assert plant.surface == 'tile' and plant._tire_law.scale == 1.0
    assert plant.rolling_resistance_torque == 0.0 and plant._env_static


def test_rolling_resistance_slows_the_free_wheel(robot, quiet_params):
    """Open loop, no motor torque: rolling resistance C_rr N r_w decelerates the robot."""
    def final_speed(rolling: bool, surface: str) -> float:
        params = quiet_params.replace(rolling_resistance=rolling, surface=surface,
                                      initial_wheel_speed=3.0)
        plant = Plant(robot, params, 0, options=PlantOptions(tire_friction=False,
                                                             turntable_friction=False))
        for _ in range(3):
            plant.step(0.0, 0.0)
        return plant.truth().wheel_speed + plant.truth().pitch_rate
    free = final_speed(False, 'tile')
    tile = final_speed(True, 'tile')
    mat = final_speed(True, 'rubber_mat')
    assert mat < tile < free
    # the mat's C_rr is 5x tile's: the speed loss scales accordingly (linear model)
    assert (free - mat) == pytest.approx(5.0 * (free - tile), rel=1e-3)


def test_switch_while_running_applies_from_now(robot, quiet_params):
    env = Environment(parse_surface_switches('[{t: 5.0, surface: tile}]'))
    plant = Plant(robot, quiet_params, 0, environment=env,
                  options=PlantOptions(prescribed_wheel_speed=True))
    for _ in range(3):
        plant.step(0.0, 0.0)
    plant.switch_surface('dry_asphalt')
    assert plant.truth().surface == 'dry_asphalt'
    plant.step(0.0, 0.0)
    assert plant.truth().surface == 'dry_asphalt'
    assert plant._tire_law.scale == SURFACE_PRESETS['dry_asphalt'].friction_scale
    assert plant._map.default_at(5.0) == 'tile'          # the scripted switch still follows
    with pytest.raises(ParameterError, match="'ice' is not a surface"):
        plant.switch_surface('ice')


def test_neutral_environment_reproduces_the_default_bit_for_bit(robot, plant_params):
    """Ground map, switches and faults that change nothing leave the trajectory (and the
    noise sequence) exactly as the default plant's."""
    neutral = Environment(
        ground_map=parse_ground_map('[{surface: tile, x_min: -100.0}]'),
        switches=parse_surface_switches('[{t: 0.5, surface: tile}]'),
        events=parse_disturbances('[{t: 0.2, kind: torque_loss, motor: yaw, fraction: 0.0}, '
                                  '{t: 0.3, kind: bias_step, line: roll_rate, step: 0.0}]'))

    def run(environment):
        plant = Plant(robot, plant_params, 11, environment=environment)
        out = []
        for k in range(25):
            plant.step(0.05 * math.sin(0.4 * k), 0.3 * math.sin(0.7 * k))
            out.append((plant.measure(), plant.truth()))
        return out
    assert run(neutral) == run(None)
