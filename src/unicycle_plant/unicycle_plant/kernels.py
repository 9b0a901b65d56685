"""The generated C of the nonlinear model, or ``None``.

:data:`KERNELS` is the extension module ``unicycle_plant._threebody``: the ``rk4`` and
``constrained`` closures of :mod:`unicycle_model.threebody_generated` translated into C by
:mod:`unicycle_plant.kernels_codegen` (``_threebody.c``, built by ``setup.py``).
:class:`~unicycle_plant.nonlinear.NonlinearDynamics` calls them instead of the Python
closures; they perform the same floating-point operations in the same order and are
bit-identical (``src/unicycle_plant/test/test_kernels.py``).  ``None`` where the extension
is not built (a test fails then).  Read when a model is built: objects built afterwards use
whatever :data:`KERNELS` is then (tests set it to ``None`` for the reference).
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ['KERNELS', 'load']


def load() -> ModuleType | None:
    """The extension module, ``None`` when it is not built."""
    try:
        module: ModuleType = importlib.import_module('unicycle_plant._threebody')
    except ImportError:
        return None
    return module


KERNELS: ModuleType | None = load()
