"""Shared set-up of the cross-package tests (node graph over real DDS).

Every graph test isolates itself: its own ``ROS_DOMAIN_ID`` and discovery restricted to
the local machine.  Helpers live in ``graph_helpers.py`` (importable from the tests).
The environment of these tests (config directory, localhost discovery) is set by the
session fixture :func:`workspace_env` and restored when the session ends; importing this
file changes only ``sys.path``.
"""

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


@pytest.fixture(scope='session', autouse=True)
def workspace_env() -> Iterator[None]:
    """``UNICYCLE_CONFIG_DIR`` (the workspace's config/) and localhost-only discovery for
    the tests of this directory and the processes they start; restored afterwards."""
    with pytest.MonkeyPatch.context() as env:
        env.setenv('UNICYCLE_CONFIG_DIR', str(HERE.parent / 'config'))
        env.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        yield
