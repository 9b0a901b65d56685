"""``analyze <bag> --csv DIR``: one CSV file per topic, for spreadsheets, pandas, MATLAB.

Each file is named after its topic (``/unicycle/imu`` → ``unicycle.imu.csv``,
``/clock`` → ``clock.csv``); one row per message in log-time order; columns
``log_time [ns]``, ``t [s]`` (since the bag's first message), then every field of the
message flattened (:func:`unicycle_analysis.messages.flatten`: ``angular_velocity.x``,
``velocity[1]``, ``header.stamp.sec``), each header carrying its SI unit in brackets
(from the message definition's comments, :func:`unicycle_analysis.messages.field_unit`),
e.g. ``torque [N*m]``.  Arrays whose length varies between messages get the columns of
the longest (empty cells elsewhere).  No ROS dependency.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from unicycle_bag.bag_reader import read_bag

from .messages import field_unit, flatten

__all__ = ['export_csv', 'csv_name']


def csv_name(topic: str) -> str:
    """File name of a topic's CSV."""
    return topic.strip('/').replace('/', '.') + '.csv'


def _cell(value: Any) -> Any:
    if isinstance(value, float):
        return repr(value)          # shortest exact round trip (17 significant digits)
    if isinstance(value, bool):
        return int(value)
    return value


def export_csv(bag: str | Path, out_dir: str | Path) -> list[Path]:
    """Write one CSV per topic of ``bag`` into ``out_dir`` (created).

    :returns: the files written
    :raises BagReadError: when the bag cannot be read
    """
    data = read_bag(bag)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    first = min((s for msgs in data.messages.values() for s, _ in msgs), default=0)
    written = []
    for topic in sorted(data.messages):
        msgs = sorted(data.messages[topic], key=lambda sm: sm[0])
        msgtype = data.topics.get(topic, '')
        definition = data.definitions.get(msgtype)
        rows = [dict(flatten(m)) for _, m in msgs]
        columns: list[str] = []
        seen: set[str] = set()
        for row in rows:
            for key in row:
                if key not in seen:
                    seen.add(key)
                    columns.append(key)
        header = ['log_time [ns]', 't [s]'] + [
            f'{c} [{u}]' if (u := field_unit(msgtype, c, definition)) else c for c in columns]
        path = out / csv_name(topic)
        with open(path, 'w', newline='', encoding='utf-8') as f:
            w = csv.writer(f)
            w.writerow(header)
            for (stamp, _), row in zip(msgs, rows):
                w.writerow([stamp, repr((stamp - first) * 1e-9)]
                           + [_cell(row[c]) if c in row else '' for c in columns])
        written.append(path)
    return written
