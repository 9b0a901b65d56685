"""Shared set-up of the cross-package tests (node graph over real DDS).

Every graph test isolates itself: its own ``ROS_DOMAIN_ID`` and discovery restricted to
the local machine.
"""

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / 'config'

os.environ['UNICYCLE_CONFIG_DIR'] = str(CONFIG)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def graph_env(domain: int) -> dict[str, str]:
    """Environment of one test's graph: its own domain, localhost discovery."""
    return {'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
