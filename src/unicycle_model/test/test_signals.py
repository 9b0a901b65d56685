"""``all_finite``: every float field of a signal dataclass finite; other fields ignored."""

from __future__ import annotations

import dataclasses
import math

import pytest

from unicycle_model.signals import Measurement, Setpoint, all_finite


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize('field', range(7))
def test_a_non_finite_measurement_field_is_found(field, bad):
    values = [0.1 * i for i in range(7)]
    assert all_finite(Measurement(*values))
    values[field] = bad
    assert not all_finite(Measurement(*values))


def test_fields_that_are_not_floats_are_not_checked():
    @dataclasses.dataclass(frozen=True)
    class Mixed:
        speed: float
        label: str
        flag: bool
        count: int

    assert all_finite(Mixed(1.0, 'nan', True, 3))
    assert not all_finite(Mixed(math.nan, 'x', False, 0))
    assert all_finite(Setpoint(3.0, 0.1)) and not all_finite(Setpoint(math.inf, 0.0))
