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

import yaml
from mcap.records import Channel, Message, Metadata, Schema

from unicycle_scenario.bag_format import RECOVERED_KEY

from .bag_reader import BagReadError, bag_files, scan_mcap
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


def recover_bag(directory: str | Path, keep_original: bool = True) -> RecoveryReport:
    """Rewrite a bag whose writer was killed as a closed, fully indexed bag.

    Reads every whole record of the MCAP file (:func:`~unicycle_bag.bag_reader.scan_mcap`:
    to a cut at the end, past a damaged chunk to the intact ones after it), then writes
    the schemas, channels, metadata records and messages (in log-time order) to a new
    MCAP file with summary and a new ``metadata.yaml``.  A closed bag is rewritten
    unchanged in content.

    :param directory: the bag directory (``metadata.yaml`` optional)
    :param keep_original: keep the old MCAP file as ``<name>.orig``
    :raises BagReadError: when the directory holds no MCAP file, or one that is not a bag
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise BagReadError(f'{directory}: not a bag directory')
    storage = bag_files(directory)[0]
    try:
        meta = yaml.safe_load((directory / 'metadata.yaml').read_text(encoding='utf-8'))
        info = dict(meta['rosbag2_bagfile_information'])
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        info = {}                 # the topics and custom data come from the file alone
    scan = scan_mcap(storage)
    if not any(isinstance(r, (Schema, Channel, Message, Metadata)) for r in scan.records):
        raise BagReadError(f'{directory}: the bag holds no topic, message or metadata'
                           + (f' ({scan.problem})' if scan.problem else ' (empty)')
                           + ': nothing to recover')
    records, complete, problem = scan.records, scan.complete, scan.problem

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
    """Console script ``bag_recover <bag_dir>...``: repair bags of killed recorders.

    Exit status: 0 every bag rewritten, 2 one is no bag (not an MCAP file, nothing in it),
    1 one could not be rewritten."""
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
        except BagReadError as err:
            print(f'bag_recover: {err}', file=sys.stderr)
            status = 2
            continue
        except (OSError, KeyError, ValueError, BagWriterError) as err:
            print(f'{bag}: cannot recover: {err}', file=sys.stderr)
            status = status or 1
            continue
        state = 'intact' if report.complete else f'damaged or cut short ({report.problem})'
        print(f'{bag}: {report.messages} messages recovered, file was {state}')
    return status


if __name__ == '__main__':  # pragma: no cover
    sys.exit(recover_main())
