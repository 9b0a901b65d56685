"""Recovery of a bag whose writer was killed: ``bag_recover <bag_dir>...``.

:class:`~unicycle_bag.bag_writer.BagWriter` keeps its file a valid MCAP file ending after
the last complete chunk; a process dying inside that one ``write`` call can still leave it
cut short.  :func:`recover_bag` reads every complete record and rewrites the bag closed and
fully indexed.  No ROS dependency.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from unicycle_scenario.bag_format import RECOVERED_KEY

from .bag_writer import BagWriter, BagWriterError, QosSpec, TopicSpec
from .msg_definitions import message_definition

__all__ = ['RecoveryReport', 'recover_bag', 'recover_main']


@dataclass(frozen=True)
class RecoveryReport:
    """What :func:`recover_bag` found.

    :param messages: messages recovered
    :param per_topic: messages recovered per topic
    :param complete: ``True`` when the file was intact to its end (a closed bag)
    :param problem: why reading stopped early ('' when complete)
    :param original: where the original MCAP file was kept (``None`` if not kept)
    """

    messages: int
    per_topic: dict[str, int]
    complete: bool
    problem: str
    original: Path | None


def _read_records(path: Path) -> tuple[list[Any], bool, str]:
    records: list[Any] = []
    try:
        with open(path, 'rb') as f:
            for record in StreamReader(f, validate_crcs=True).records:
                records.append(record)
    except Exception as err:  # noqa: BLE001 - a truncated file ends in any parse error
        return records, False, f'{type(err).__name__}: {err}'
    return records, True, ''


def recover_bag(directory: str | Path, keep_original: bool = True) -> RecoveryReport:
    """Rewrite a bag whose writer was killed as a closed, fully indexed bag.

    Reads every complete record of the MCAP file (stopping at a truncated one), then
    writes the schemas, channels, metadata records and messages (in log-time order) to a
    new MCAP file with summary and a new ``metadata.yaml``.  A closed bag is rewritten
    unchanged in content.

    :param directory: the bag directory (with ``metadata.yaml``)
    :param keep_original: keep the old MCAP file as ``<name>.orig``
    :raises FileNotFoundError: when the directory has no ``metadata.yaml`` or MCAP file
    """
    directory = Path(directory)
    meta = yaml.safe_load((directory / 'metadata.yaml').read_text(encoding='utf-8'))
    info = meta['rosbag2_bagfile_information']
    storage = directory / Path(info['relative_file_paths'][0]).name
    records, complete, problem = _read_records(storage)

    schemas = {r.id: r for r in records if isinstance(r, Schema)}
    channels = {r.id: r for r in records if isinstance(r, Channel)}
    messages = sorted((r for r in records if isinstance(r, Message)
                       and r.channel_id in channels), key=lambda m: (m.log_time, m.sequence))
    metadata = [r for r in records if isinstance(r, Metadata) and r.name != 'rosbag2']

    topics: list[TopicSpec] = []
    for channel in channels.values():
        schema = schemas.get(channel.schema_id)
        qos_list = yaml.safe_load(channel.metadata.get('offered_qos_profiles', '') or '[]')
        qos = QosSpec.from_rosbag2(qos_list[0]) if qos_list else QosSpec()
        topics.append(TopicSpec(channel.topic, schema.name if schema else 'unknown/msg/Unknown',
                                qos, schema.data.decode('utf-8') if schema else '',
                                channel.metadata.get('topic_type_hash', '')))
    known = {t.name for t in topics}
    for entry in info.get('topics_with_message_count', []):      # topics that never got data
        tm = entry['topic_metadata']
        if tm['name'] in known:
            continue
        profiles = tm.get('offered_qos_profiles') or []
        if isinstance(profiles, str):
            profiles = yaml.safe_load(profiles) or []
        qos = QosSpec.from_rosbag2(profiles[0]) if profiles else QosSpec()
        try:
            topics.append(TopicSpec(tm['name'], tm['type'], qos, None,
                                    tm.get('type_description_hash', '')))
            message_definition(tm['type'])
        except LookupError:
            topics.pop()      # definition unknown here: nothing to keep but the name

    custom = dict(info.get('custom_data') or {})
    tmp = directory / '.recovering'
    if tmp.exists():
        shutil.rmtree(tmp)
    writer = BagWriter(tmp, topics, reorder_window_ns=0, storage_name=storage.name,
                       custom_data=custom)
    for record in metadata:
        writer.add_metadata(record.name, record.metadata)
    channel_topic = {c.id: c.topic for c in channels.values()}
    per_topic: dict[str, int] = {t.name: 0 for t in topics}
    for m in messages:
        topic = channel_topic[m.channel_id]
        writer.write(topic, m.data, m.log_time, m.publish_time)
        per_topic[topic] += 1
    writer.custom_data[RECOVERED_KEY] = 'complete' if complete else problem
    writer.close()

    original: Path | None = None
    if keep_original:
        original = storage.with_name(storage.name + '.orig')
        os.replace(storage, original)
    os.replace(tmp / storage.name, storage)
    os.replace(tmp / 'metadata.yaml', directory / 'metadata.yaml')
    shutil.rmtree(tmp)
    return RecoveryReport(sum(per_topic.values()), per_topic, complete, problem, original)


def recover_main(argv: Iterable[str] | None = None) -> int:
    """Console script ``bag_recover <bag_dir>...``: repair bags of killed recorders."""
    parser = argparse.ArgumentParser(prog='bag_recover',
                                     description=(recover_bag.__doc__ or '').split('\n')[0])
    parser.add_argument('bags', nargs='+', type=Path, help='bag directories')
    parser.add_argument('--no-backup', action='store_true',
                        help='do not keep the original MCAP file as <name>.orig')
    args = parser.parse_args(None if argv is None else list(argv))
    status = 0
    for bag in args.bags:
        try:
            report = recover_bag(bag, keep_original=not args.no_backup)
        except (OSError, KeyError, ValueError, BagWriterError) as err:
            print(f'{bag}: cannot recover: {err}', file=sys.stderr)
            status = 1
            continue
        state = 'intact' if report.complete else f'truncated ({report.problem})'
        print(f'{bag}: {report.messages} messages recovered, file was {state}')
    return status


if __name__ == '__main__':  # pragma: no cover
    sys.exit(recover_main())
