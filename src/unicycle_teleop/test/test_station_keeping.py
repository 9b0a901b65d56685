"""The figure-eight of the hold mode: its design, and its centre loop on a kinematic robot."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.special import jv

from unicycle_model.signals import Setpoint
from unicycle_teleop.station_keeping import (
    SWING,
    StationKeeper,
    StationKeepingParams,
    _nominal_path,
    design_figure_eight,
    place_poles,
    ramp,
)

T = 1 / 18.2
R_W = 0.2476617


@pytest.fixture()
def params(teleop_params) -> StationKeepingParams:
    return teleop_params.station_keeping


def test_the_swing_is_the_first_zero_of_j0_and_the_path_closes(params, teleop_params):
    assert abs(jv(0, SWING)) < 1e-12 and 2.40 < SWING < 2.41
    d = design_figure_eight(params, teleop_params.shaping.heading_rate_limit, R_W)
    path = _nominal_path(d.speed, d.swing, d.frequency)
    assert np.hypot(*path[-1]) < 1e-6 * d.radius                  # closed: no mean drift
    mid = len(path) // 2                                          # half a period on: the
    assert np.hypot(*path[mid]) < 1e-3 * d.radius                 # crossing point again
    # a swing off the zero drifts: J0(a) v per second along the axis
    drift = _nominal_path(d.speed, 2.2, d.frequency)[-1]
    assert drift[0] == pytest.approx(jv(0, 2.2) * d.speed * d.period, rel=1e-3)


def test_frequency_and_size_follow_the_heading_rate_limit(params, teleop_params):
    limit = teleop_params.shaping.heading_rate_limit
    d = design_figure_eight(params, limit, R_W)
    assert d.peak_heading_rate == pytest.approx(params.rate_fraction * limit)
    assert d.peak_heading_rate <= limit
    assert d.speed == pytest.approx(R_W * params.wheel_speed)
    # size ~ v / w: twice the speed or half the rate, twice the figure
    d2 = design_figure_eight(dataclasses.replace(params, wheel_speed=2 * params.wheel_speed),
                             limit, R_W)
    d3 = design_figure_eight(params, limit / 2, R_W)
    assert d2.radius == pytest.approx(2 * d.radius, rel=1e-9)
    assert d3.radius == pytest.approx(2 * d.radius, rel=1e-9)
    # first harmonic of the width: 2 J1(a) v / w (the higher ones add ~10 %)
    assert 1.0 < d.half_width / (2 * jv(1, SWING) * d.speed / d.frequency) < 1.2


def test_bad_design_inputs_name_the_parameter(params):
    with pytest.raises(ValueError, match='heading_rate_limit'):
        design_figure_eight(params, 0.0, R_W)
    with pytest.raises(ValueError, match='wheel_radius'):
        design_figure_eight(params, 0.35, math.nan)
    with pytest.raises(ValueError, match='period'):
        StationKeeper(design_figure_eight(params, 0.35, R_W), -1.0)
    with pytest.raises(RuntimeError, match='enter'):
        StationKeeper(design_figure_eight(params, 0.35, R_W), T).step(0.0, 0.0, 0.1)


def fly(keeper: StationKeeper, steps: int, drift: tuple[float, float] = (0.0, 0.0),
        heading0: float = 0.3) -> np.ndarray:
    """A kinematic robot that follows the heading setpoint exactly, pushed by a steady
    ``drift`` [m/s] (what a heading-loop lag or a slope would do); its positions relative
    to the centre held (the ramp's compensated offset from the entry point)."""
    sp = Setpoint(keeper.design.wheel_speed, heading0)
    x = y = 0.0
    keeper.enter(x, y, sp)
    v = keeper.design.speed
    out = []
    for _ in range(steps):
        sp = keeper.step(x, y, v)
        x += T * (v * math.cos(sp.heading) + drift[0])
        y += T * (v * math.sin(sp.heading) + drift[1])
        out.append((x, y))
    off = keeper.design.centre_offset
    c, s = math.cos(heading0), math.sin(heading0)
    centre = np.array([c * off[0] - s * off[1], s * off[0] + c * off[1]])
    return np.array(out) - centre


def test_the_centre_loop_rejects_a_steady_drift(params, teleop_params):
    limit = teleop_params.shaping.heading_rate_limit
    d = design_figure_eight(params, limit, R_W)
    periods = 12
    steps = round(periods * d.period / T)
    push = (0.004, -0.003)                          # m/s: 0.3 m per figure
    held = fly(StationKeeper(d, T), steps, push)
    free = fly(StationKeeper(design_figure_eight(
        dataclasses.replace(params, max_correction=0.0), limit, R_W), T), steps, push)
    last = slice(-round(d.period / T), None)        # the last figure
    centre_held = np.hypot(*held[last].mean(axis=0))
    centre_free = np.hypot(*free[last].mean(axis=0))
    assert centre_free > 0.9 * math.hypot(*push) * (periods - 0.5) * d.period
    assert centre_held < 0.1 * d.radius
    after_ramp = slice(round(d.ramp_time / T), None)
    assert np.max(np.hypot(held[after_ramp, 0], held[after_ramp, 1])) < 1.5 * d.radius


def test_without_disturbance_it_flies_the_nominal_figure(params, teleop_params):
    d = design_figure_eight(params, teleop_params.shaping.heading_rate_limit, R_W)
    keeper = StationKeeper(d, T)
    path = fly(keeper, round(3 * d.period / T))
    after_ramp = path[round(d.ramp_time / T):]
    # the ramp's offset is compensated: the figure settles about the centre held
    assert np.max(np.hypot(after_ramp[:, 0], after_ramp[:, 1])) == pytest.approx(d.radius,
                                                                                  rel=0.02)
    assert np.hypot(*after_ramp[-round(d.period / T):].mean(axis=0)) < 0.02 * d.radius
    # from the entry point (where the robot was), the largest distance is the design's
    assert np.max(np.hypot(*(path - path[0]).T)) == pytest.approx(d.entry_distance, rel=0.03)
    assert max(abs(c) for c in keeper.corrections) < 0.01


def test_entry_is_bumpless_and_rates_stay_under_the_limit(params, teleop_params):
    limit = teleop_params.shaping.heading_rate_limit
    d = design_figure_eight(params, limit, R_W)
    keeper = StationKeeper(d, T)
    keeper.enter(1.0, 2.0, Setpoint(0.5, 0.7))
    psi = [0.7] + [keeper.step(1.0 + 0.01 * k, 2.0, d.speed).heading for k in range(2000)]
    rates = np.abs(np.diff(psi)) / T
    assert abs(psi[1] - 0.7) < 1e-4                 # continuous: the swing starts at zero
    assert rates[0] < 1e-3 * limit                  # and at rest (a(0) = a'(0) = 0)
    assert rates[1] < rates[5] < rates[20]          # then turns smoothly
    assert rates.max() <= d.peak_heading_rate * (1 + 1e-9)
    # the axis is the entry heading: the swing is centred on it (corrections aside)
    bare = StationKeeper(design_figure_eight(dataclasses.replace(params, max_correction=0.0),
                                             limit, R_W), T)
    bare.enter(1.0, 2.0, Setpoint(0.5, 0.7))
    psi = [bare.step(1.0, 2.0, d.speed).heading for k in range(3000)]
    one = np.array(psi[round(d.ramp_time / T):][:round(d.period / T)])
    assert (one.max() + one.min()) / 2 == pytest.approx(0.7, abs=0.01)
    assert (one.max() - one.min()) / 2 == pytest.approx(SWING, rel=0.01)
    # a non-finite estimate holds the correction's input, never a non-finite setpoint
    assert math.isfinite(keeper.step(math.nan, math.nan, math.nan).heading)


def test_the_ramp_starts_at_rest_and_ends_at_one():
    h = 1e-6
    assert ramp(-1.0) == ramp(0.0) == 0.0 and ramp(1.0) == ramp(2.0) == 1.0
    assert ramp(h) / h < 1e-5                       # s'(0) = 0
    assert (1.0 - ramp(1.0 - h)) / h < 1e-5         # s'(1) = 0
    u = np.linspace(0.0, 1.0, 101)
    assert np.all(np.diff([ramp(x) for x in u]) > 0.0)
    assert ramp(0.5) == pytest.approx(0.5)


def test_the_ramps_offset_is_that_of_the_nominal_path(params, teleop_params):
    """Along the axis the ramp runs ahead by about v int J0(a(t)) dt."""
    d = design_figure_eight(params, teleop_params.shaping.heading_rate_limit, R_W)
    t = np.linspace(0.0, d.ramp_time, 2001)
    ahead = d.speed * np.trapezoid(jv(0, SWING * np.array([ramp(x) for x in t / d.ramp_time])),
                                   t)
    # the rest of the along-axis offset is the 2 theta harmonic's phase at the ramp's end
    assert abs(d.centre_offset[0] - ahead) < d.half_length
    assert d.entry_distance > d.radius


def centring_run(keeper: StationKeeper, periods: float, rest: float,
                 bias: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The keeper on a kinematic robot whose turntable follows the heading turned from
    ``rest`` at the design's slope, plus a steady ``bias`` [rad/s]: axis and turntable."""
    d = keeper.design
    sp = Setpoint(d.wheel_speed, 0.0)
    keeper.enter(0.0, 0.0, sp)
    x = y = 0.0
    axes, table = [], []
    for _ in range(round(periods * d.period / T)):
        w_t = d.turntable_slope * (sp.heading - rest) + bias
        sp = keeper.step(x, y, d.speed, w_t)
        x += T * d.speed * math.cos(sp.heading)
        y += T * d.speed * math.sin(sp.heading)
        axes.append(keeper.axis)
        table.append(w_t)
    return np.array(axes), np.array(table)


def test_the_centring_law_turns_the_axis_against_a_turntable_bias(params, teleop_params):
    d = design_figure_eight(params, teleop_params.shaping.heading_rate_limit, R_W)
    assert d.turntable_slope < 0.0
    assert d.centring_rate == pytest.approx(d.centre_frequency / params.centring_separation)
    n = round(d.period / T)
    # a steady bias, open loop (no slope in the turntable model): the axis turns at
    # -k_c bias / s_t once one period of samples is there, the way that removes it
    bias = 2.0
    keeper = StationKeeper(d, T)
    keeper.enter(0.0, 0.0, Setpoint(d.wheel_speed, 0.0))
    for k in range(n + 200):
        keeper.step(0.0, 0.0, d.speed, bias)
        if k == n - 2:
            assert keeper.axis == 0.0                 # not before a full period
    rate = -d.centring_rate * bias / d.turntable_slope
    before = keeper.axis
    keeper.step(0.0, 0.0, d.speed, bias)
    assert (keeper.axis - before) / T == pytest.approx(rate, rel=1e-9)
    assert rate > 0.0              # s_t < 0: a positive bias turns the axis positive
    # closed loop: a rest point off the swing's centre (a bias) decays at k_c
    periods = 16
    axes, table = centring_run(StationKeeper(d, T), periods, rest=0.0, bias=bias)
    mean_end = table[-n:].mean()
    tau = (periods - 1.5) * d.period * d.centring_rate      # time constants after the delay
    assert 0.0 < mean_end < bias * math.exp(-0.5 * tau)
    assert axes[-1] == pytest.approx(-bias / d.turntable_slope, rel=0.2)
    # without a bias nothing moves (the swing's own turntable swing averages out)
    axes0, _ = centring_run(StationKeeper(d, T), 4, rest=0.0)
    assert np.max(np.abs(axes0)) < 0.02


def test_ackermann_places_the_poles_scipy_places():
    import scipy.signal

    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    poles = [complex(-0.02, 0.015), complex(-0.02, -0.015)]
    k = place_poles(a, b, poles)
    assert np.allclose(k, scipy.signal.place_poles(a, b, poles).gain_matrix, rtol=1e-9)
    eig = np.linalg.eigvals(a - b @ k)
    assert np.allclose(sorted(eig, key=lambda z: z.imag), sorted(poles, key=lambda z: z.imag))
    a3 = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -2.0, 0.5]])
    b3 = np.array([[0.0], [0.0], [1.0]])
    p3 = [-1.0, -2.0, -3.0]
    assert np.allclose(place_poles(a3, b3, p3),
                       scipy.signal.place_poles(a3, b3, p3).gain_matrix, rtol=1e-9)
    with pytest.raises(ValueError, match='controllable'):
        place_poles(a, np.array([[1.0], [0.0]]), poles)
