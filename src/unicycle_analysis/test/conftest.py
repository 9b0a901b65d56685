"""Fixtures of the analysis tests (helpers in synthetic_runs.py)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest


def _load(name: str):
    """Import a helper of this directory by path (the directory is not put on sys.path:
    it holds a conftest.py that would shadow others)."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            name, Path(__file__).resolve().parent / f'{name}.py')
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


_helpers = _load('synthetic_runs')
unicycle_typestore, write_rosbags_bag = _helpers.unicycle_typestore, _helpers.write_rosbags_bag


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
