"""Makes the helper module bag_samples.py importable under --import-mode=importlib.

It is loaded by file path and registered as ``bag_samples``; the test directory itself
is not put on ``sys.path`` (it holds a ``conftest.py`` that would shadow others).
"""

import importlib.util
import sys
from pathlib import Path


def _load(name: str) -> None:
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            name, Path(__file__).resolve().parent / f'{name}.py')
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)


_load('bag_samples')
