"""Parameters of the ``robot_state`` node (``view.*``): what the view needs of the run.

The graph runner and the launch file set both from the scenario
(:func:`unicycle_scenario.run_params.graph_node_params`).  No ROS import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from unicycle_model.environment import Environment, load_environment
from unicycle_model.paramset import ParamSet, param

__all__ = ['ViewParams']


@dataclass(frozen=True)
class ViewParams(ParamSet):
    """``view.*``: the scenario's floor and events, and where the robot was placed."""

    environment_file: str = param('', doc="file with the run's ground_map and disturbances "
                                          "(the scenario file, as plant.environment_file); "
                                          "'' = none: no floor regions, no pushes drawn",
                                  source='scenario', default='')
    initial_heading: float = param('rad', -2.0 * math.pi, 2.0 * math.pi, default=0.0,
                                   doc='heading the robot was placed at (dead reckoning '
                                       'starts there, at the origin)',
                                   source='scenario initial.heading')

    def environment(self) -> Environment:
        """The environment of :attr:`environment_file` (empty for ``''``).

        :raises ConfigError: naming the file, the key and the problem
        """
        if not self.environment_file:
            return Environment()
        return load_environment(Path(self.environment_file))
