"""The structured report of one run, written by the time master, read by the runners.

The time master (the plant node's :class:`unicycle_lockstep.lockstep_master.LockstepMaster`)
writes :data:`REPORT_FILE` into the run directory (parameter ``run.report_file``) when
stepping starts (``status: stepping``), about once a second while it steps (the steps so
far), and again when the run ends; the same YAML text is
the value :data:`~unicycle_scenario.bag_format.RUN_REPORT_KEY` of its final
``/diagnostics`` status, which the recorder stores in the bag as the metadata record
:data:`~unicycle_scenario.bag_format.RUN_REPORT_METADATA_NAME` (``unicycle_run_report``).
Runners read it instead of scraping logs.  No ROS import.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

__all__ = ['RunReport', 'REPORT_FILE', 'STATUSES', 'write_run_report', 'read_run_report']

#: File name of the report in a run directory.
REPORT_FILE = 'run_report.yaml'
#: ``starting``: waiting for participants; ``stepping``: running; ``complete``: ran its
#: duration; ``fell``: ended by a fall; ``stalled``: a participant stopped answering;
#: ``startup_failed``: participants never appeared (or the graph was not the topology's);
#: ``foreign_publisher``: a publisher outside the topology on the graph's topics stopped
#: it; ``interrupted``: stopped from outside.
STATUSES = ('starting', 'stepping', 'complete', 'fell', 'stalled', 'startup_failed',
            'foreign_publisher', 'interrupted')


@dataclass(frozen=True)
class RunReport:
    """How a run went, from the time master's point of view.

    :param status: one of :data:`STATUSES`
    :param exit_code: the time master's exit status (0 complete, 1 fell, 3 stalled or could
        not start); ``None`` while running
    :param mode: ``lockstep`` or ``realtime``
    :param steps: steps integrated
    :param sim_time: simulated time reached [s]
    :param wall_time: wall time since stepping started [s]
    :param real_time_factor: ``sim_time / wall_time`` [1]; NaN before the end
    :param message: one line, as logged
    :param participants: the nodes the time master waited for
    :param stalled: participants blamed for a stall
    :param waiting_for: topics the time master waited for at a stall
    :param verdicts: plant-side times [s] (``fall_time`` or ``None``, ``overspeed_time``,
        ``wheel_saturation_time``, ...)
    :param jitter: realtime period statistics (``p50_ms``, ``p99_ms``, ``max_ms``: period
        error; ``late_p50_ms``, ``late_p99_ms``, ``late_max_ms``: lateness after the deadline;
        ``missed_periods``, ``missed_deadlines``; ``gc_*``: the slack collections --
        :mod:`unicycle_lockstep.deadline`); empty in lockstep
    :param silent_for: realtime, a run ended by a dead participant: how long each silent
        step input (topic) or heartbeat (topic or participant) had been silent [s wall] --
        the time since it was last heard, so a bound on the detection delay of its death
    :param foreign: the publishers outside the topology that stopped the run, each as
        ``node <name> (namespace <ns>, GID <gid>) on <topic>``
    """

    status: str
    exit_code: int | None = None
    mode: str = 'lockstep'
    steps: int = 0
    sim_time: float = 0.0
    wall_time: float = 0.0
    real_time_factor: float = math.nan
    message: str = ''
    participants: tuple[str, ...] = ()
    stalled: tuple[str, ...] = ()
    waiting_for: tuple[str, ...] = ()
    verdicts: Mapping[str, float | None] = field(default_factory=dict)
    jitter: Mapping[str, float] = field(default_factory=dict)
    silent_for: Mapping[str, float] = field(default_factory=dict)
    foreign: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f'run report status = {self.status!r}: expected one of '
                             f'{", ".join(STATUSES)}')

    @property
    def finished(self) -> bool:
        """``True`` once the run has ended (any status but starting/stepping)."""
        return self.status not in ('starting', 'stepping')

    def to_dict(self) -> dict[str, Any]:
        """Plain data (lists for tuples, ``None`` for a NaN real-time factor)."""
        out = asdict(self)
        for key in ('participants', 'stalled', 'waiting_for', 'foreign'):
            out[key] = list(out[key])
        out['verdicts'] = dict(self.verdicts)
        out['jitter'] = dict(self.jitter)
        out['silent_for'] = dict(self.silent_for)
        if not math.isfinite(self.real_time_factor):
            out['real_time_factor'] = None
        return out

    def to_yaml(self) -> str:
        """The report as YAML text (block style, keys in field order)."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> RunReport:
        """Inverse of :meth:`to_dict`.

        :raises ValueError: on an unknown key or a bad status
        """
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(doc) - known)
        if unknown:
            raise ValueError(f'run report: unknown key(s) {", ".join(unknown)}')
        values = dict(doc)
        for key in ('participants', 'stalled', 'waiting_for', 'foreign'):
            if key in values:
                values[key] = tuple(values[key] or ())
        if values.get('real_time_factor') is None:
            values['real_time_factor'] = math.nan
        return cls(**values)

    @classmethod
    def from_yaml(cls, text: str) -> RunReport:
        """Inverse of :meth:`to_yaml`.

        :raises ValueError: when the text is not a report
        """
        doc = yaml.safe_load(text)
        if not isinstance(doc, Mapping):
            raise ValueError('run report: expected a mapping')
        return cls.from_dict(doc)


def write_run_report(path: str | Path, report: RunReport) -> Path:
    """Write the report atomically (a reader never sees half a file)."""
    path = Path(path)
    tmp = path.with_name(f'.{path.name}.{os.getpid()}.tmp')
    tmp.write_text(report.to_yaml(), encoding='utf-8')
    os.replace(tmp, path)
    return path


def read_run_report(path: str | Path) -> RunReport | None:
    """The report at ``path`` (a file, or a run directory holding :data:`REPORT_FILE`);
    ``None`` when there is none yet.

    :raises ValueError: when the file is not a report
    """
    path = Path(path)
    if path.is_dir():
        path = path / REPORT_FILE
    try:
        text = path.read_text(encoding='utf-8')
    except FileNotFoundError:
        return None
    return RunReport.from_yaml(text)
