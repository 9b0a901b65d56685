"""Shared fixtures: the robot of config/robot.yaml, the plant of config/plant.yaml, and the
package's modules interpreted from their sources (the reference of the compiled ones)."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from types import ModuleType

import pytest

import unicycle_plant
from unicycle_model.config import load_robot_params
from unicycle_model.params import RobotParams
from unicycle_plant.params import PlantParams, load_plant_params
from unicycle_plant.plant import PlantOptions

CONFIG_DIR = Path(__file__).resolve().parents[3] / 'config'
ROBOT_YAML = CONFIG_DIR / 'robot.yaml'
PLANT_YAML = CONFIG_DIR / 'plant.yaml'

#: everything but the rigid body switched off, wheel speed prescribed
BARE = PlantOptions(tire_friction=False, turntable_friction=False, output_filter=False,
                    antialias_filter=False, prescribed_wheel_speed=True)


@pytest.fixture(scope='session')
def bare() -> PlantOptions:
    """Plant options: friction and filters off, wheel speed prescribed."""
    return BARE


@pytest.fixture(scope='session')
def robot() -> RobotParams:
    """Physical parameters from ``config/robot.yaml``."""
    return load_robot_params([ROBOT_YAML])


@pytest.fixture(scope='session')
def plant_params() -> PlantParams:
    """Plant parameters from ``config/plant.yaml``."""
    return load_plant_params([PLANT_YAML])


@pytest.fixture(scope='session')
def quiet_params(plant_params: PlantParams) -> PlantParams:
    """``config/plant.yaml`` with the sensor noise off."""
    return plant_params.replace(noise=False)


#: the name under which :func:`interpreted` loads the package from its ``.py`` files
INTERPRETED = '_unicycle_plant_interpreted'


class _SourceFinder(importlib.abc.MetaPathFinder):
    """Finds ``INTERPRETED`` and its modules as the ``.py`` files of the installed package,
    never the compiled extensions beside them (which the normal import prefers)."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory

    def find_spec(self, name: str, path: Sequence[str] | None = None,
                  target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if name == INTERPRETED:
            return importlib.util.spec_from_file_location(
                name, self.directory / '__init__.py', submodule_search_locations=[])
        if name.startswith(INTERPRETED + '.'):
            source = self.directory / (name.rpartition('.')[2] + '.py')
            return importlib.util.spec_from_file_location(
                name, source, loader=importlib.machinery.SourceFileLoader(name, str(source)))
        return None


@pytest.fixture(scope='session')
def interpreted() -> Iterator[Callable[[str], ModuleType]]:
    """``interpreted('plant')``: the module ``unicycle_plant.plant`` run by the interpreter
    from its source, with the package's other modules (relative imports) likewise."""
    directory = Path(unicycle_plant.__file__).parent
    finder = _SourceFinder(directory)
    sys.meta_path.insert(0, finder)

    def load(name: str) -> ModuleType:
        module = importlib.import_module(f'{INTERPRETED}.{name}')
        assert module.__file__ == str(directory / f'{name}.py'), module.__file__
        return module

    yield load
    sys.meta_path.remove(finder)
