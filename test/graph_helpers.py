"""Helpers of the graph tests."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / 'config'


def graph_env(domain: int) -> dict[str, str]:
    """Environment of one test's graph: its own domain, localhost discovery."""
    return {'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
