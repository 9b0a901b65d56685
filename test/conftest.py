"""Shared set-up of the cross-package tests (node graph over real DDS).

Every graph test isolates itself: its own ``ROS_DOMAIN_ID`` and discovery restricted to
the local machine.  Helpers live in ``graph_helpers.py`` (importable from the tests).
"""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
os.environ['UNICYCLE_CONFIG_DIR'] = str(HERE.parent / 'config')
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
