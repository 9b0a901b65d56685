"""Whole closed-loop runs with the compiled plant kernels and without them give
the same trajectories bit for bit: every sample of the truth and of the measurements, every
command, on scenarios that take each path of the plant's step (a static floor; surface
changes and pushes, sub-step by sub-step)."""

from __future__ import annotations

import dataclasses
import struct

import pytest

from unicycle_plant import kernels
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim.inprocess import run_inprocess


def _bits(run) -> bytes:
    out = []
    for series in (run.truth, run.measurements):
        for sample in series:
            for v in dataclasses.astuple(sample):
                if isinstance(v, float):
                    out.append(struct.pack('<d', v))
                else:
                    out.append(repr(v).encode())
    out += [struct.pack('<d', float(v)) for v in (*run.wheel_torque, *run.turntable_torque)]
    return b''.join(out)


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
@pytest.mark.parametrize('name', ['default', 'push', 'surface_transition'])
def test_runs_with_and_without_the_kernels_are_bit_identical(name, fidelity, monkeypatch):
    assert kernels.KERNELS is not None, 'unicycle_plant._kernels was not built'
    files = default_params_files()
    scenario = resolve_scenario(name)
    scenario = dataclasses.replace(scenario, duration=min(scenario.duration, 20.0))
    over = {'plant.fidelity': fidelity}
    compiled = run_inprocess(files, scenario, plant_overrides=over)
    monkeypatch.setattr(kernels, 'KERNELS', None)
    reference = run_inprocess(files, scenario, plant_overrides=over)
    assert len(compiled.truth) == len(reference.truth) > 300
    assert _bits(compiled) == _bits(reference)
