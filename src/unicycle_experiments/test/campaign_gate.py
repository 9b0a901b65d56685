"""Dask worker preload of the killed-worker test: a gate in front of each in-process run.

The first ``CAMPAIGN_GATE_FREE`` runs to start (over all workers: slots are claimed with
``O_EXCL`` files in ``CAMPAIGN_GATE_DIR``) go ahead; every later one marks itself
``waiting-<worker>-<slot>`` and waits until the test creates ``go``.  So the test can kill a
worker while it holds a run, on a machine of any speed: without the gate a fast machine
finished the whole campaign before the kill.  ``CAMPAIGN_GATE_MODULES`` names the modules
whose ``run_inprocess`` is wrapped: the campaign's and the one defining it (a task sent from
``python -m`` is pickled by value and finds the function in its defining module).
"""

from __future__ import annotations

import importlib
import itertools
import os
import time
from pathlib import Path
from typing import Any


def _claim(gate: Path) -> int:
    """The next free slot number, claimed atomically across processes."""
    for slot in itertools.count():
        try:
            os.close(os.open(gate / f'slot-{slot}', os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            continue
        return slot
    raise AssertionError('unreachable')


def dask_setup(worker: Any) -> None:
    """Wrap the campaign module's ``run_inprocess`` in the gate (Dask's preload hook)."""
    gate = Path(os.environ['CAMPAIGN_GATE_DIR'])
    free = int(os.environ['CAMPAIGN_GATE_FREE'])
    modules = [importlib.import_module(m) for m in os.environ['CAMPAIGN_GATE_MODULES'].split(',')]
    run = modules[0].run_inprocess

    def gated(*args: Any, **kwargs: Any) -> Any:
        slot = _claim(gate)
        if slot >= free:
            (gate / f'waiting-{worker.name}-{slot}').touch()
            while not (gate / 'go').exists():
                time.sleep(0.01)                 # polling the test's go file
        return run(*args, **kwargs)

    for module in modules:
        module.run_inprocess = gated
