"""A sustained condition is reported at each mark of its duration, and resets when it ends."""

import pytest

from unicycle_plant.sustained import Sustained


def test_sustained_overspeed_is_reported_every_mark_and_resets():
    s = Sustained(18)                          # 18 periods ~ 1 s at 18.2 Hz
    marks = [s.update(True) for _ in range(40)]
    assert [m for m in marks if m] == [18, 36]
    assert s.update(False) is None and s.periods == 0
    assert [m for m in (s.update(True) for _ in range(18)) if m] == [18]


def test_mark_must_be_positive():
    with pytest.raises(ValueError):
        Sustained(0)
