"""The compiled hot path of the plant, or ``None`` (issue 13 item 3).

:data:`KERNELS` is the extension module ``unicycle_plant._kernels`` (``_kernels.c``, built
by ``setup.py``): :meth:`~unicycle_plant.dynamics.LinearizedDynamics.advance`,
:meth:`~unicycle_plant.nonlinear.NonlinearDynamics.advance` (the generated ``rk4``,
translated by :mod:`unicycle_plant.kernels_codegen`), the filter update of
:meth:`~unicycle_plant.sensors.SensorSuite.substep` and, for a Coulomb tire and a
constant-level drive train (the default), :meth:`~unicycle_plant.plant.Plant._substep` --
the stick-slip mode selection, hold torques, segments and zero-slip events of a sub-step
(``linear_substep``, ``nonlinear_substep``; the nonlinear hold torques are the generated
``constrained``, translated like ``rk4``) -- call it instead of their Python code.
It performs the same floating-point operations in the same order and is bit-identical to
that code (``src/unicycle_plant/test/test_kernels.py`` on random inputs,
``test/test_kernels_runs.py`` on whole closed-loop runs); the Python code stays the
reference and runs where the extension is not built, or with ``UNICYCLE_LEAN_OFF``
containing ``kernel`` (the bench's A/B switch, :data:`unicycle_ros.node.LEAN_OFF_ENV`).
Read at import: objects built afterwards use whatever :data:`KERNELS` is then (tests set
it to ``None`` for the reference).
"""

from __future__ import annotations

import importlib
import os
from types import ModuleType

__all__ = ['KERNELS', 'LEAN_MEASURE', 'SUBSTEP_MEASURE', 'SUBSTEP', 'load']

#: the name of this measure in ``UNICYCLE_LEAN_OFF``
LEAN_MEASURE = 'kernel'
#: the name in ``UNICYCLE_LEAN_OFF`` of the compiled sub-step loop alone
#: (``linear_substep`` / ``nonlinear_substep``: :meth:`unicycle_plant.plant.Plant._substep`),
#: measured separately from the segment kernels it is built on
SUBSTEP_MEASURE = 'substep'


def _switched_off(measure: str) -> bool:
    """Whether ``UNICYCLE_LEAN_OFF`` (comma-separated) names ``measure``."""
    return measure in os.environ.get('UNICYCLE_LEAN_OFF', '').split(',')


def load() -> ModuleType | None:
    """The extension module, ``None`` when switched off or not built."""
    if _switched_off(LEAN_MEASURE):
        return None
    try:
        module: ModuleType = importlib.import_module('unicycle_plant._kernels')
    except ImportError:
        return None
    return module


KERNELS: ModuleType | None = load()
#: whether plants built from now on may take the compiled sub-step (with :data:`KERNELS`)
SUBSTEP: bool = not _switched_off(SUBSTEP_MEASURE)
