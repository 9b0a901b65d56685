"""Fixtures of the analysis tests (helpers in synthetic_runs.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from synthetic_runs import unicycle_typestore, write_rosbags_bag  # noqa: E402


@pytest.fixture(scope='session')
def typestore():
    """rosbags Jazzy typestore plus unicycle_msgs."""
    store = unicycle_typestore()
    if store is None:
        pytest.skip('unicycle_msgs is not built (no share/unicycle_msgs/msg in '
                    'AMENT_PREFIX_PATH)')
    return store


@pytest.fixture
def rosbags_bag_factory(tmp_path, typestore):
    """``make(name, n=..., truth_fn=..., ...)`` writes a bag with rosbags' own writer."""
    def make(name: str = 'bag', **kwargs) -> Path:
        path = tmp_path / name
        write_rosbags_bag(path, typestore, **kwargs)
        return path
    return make
