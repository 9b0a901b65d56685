#!/usr/bin/env python3
"""Digest of a bag's message payloads, per topic: is a run bit-identical to another?

``python tools/bag_digest.py <bag dir> [--topics truth,imu,...] [--json out.json]``

Reads the raw CDR payloads with rosbags (independent of our writer), in log-time order per
topic, and prints ``topic  count  sha256``.  Lockstep runs with the same seed must give the
same digests for every simulated topic before and after a refactor (``/diagnostics`` and the
recorder's bookkeeping carry wall-clock values and differ from run to run).

Each payload is hashed as rosbags serializes it again (deserialized, serialized): the CDR
alignment padding and the encapsulation header's option bytes are not content.  A
publisher's serializer leaves those bytes as its buffer held them -- stale bytes of earlier
messages, or the heap's (``visualization_msgs/MarkerArray``, with its many strings, has them
in every message) -- so raw bytes can differ where the messages do not.  For every
topic that has no such bytes the digest is the raw payload's, as before.

The ``run_id`` field (a fresh random id per run, the last field of our message types) is
hashed as zero, so two runs of one scenario and seed digest alike: such a payload is
deserialized and serialized again with ``run_id = 0``, which also zeroes the CDR padding in
front of it (the publisher's reused buffer can leave stale bytes there).  The field itself
changed the payloads (8 bytes and padding) of truth, setpoint, the three torque topics and
friction/state against bags recorded before it existed.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

#: the topics whose payloads are a pure function of the scenario and seed
SIMULATED = ('truth', 'imu', 'joint_states', 'setpoint', 'wheel/torque_cmd',
             'lateral/torque_gs', 'turntable/torque_cmd', 'friction/state', '/clock',
             '/robot_description', '/tf', '/tf_static', 'odom', 'markers')


def _msgdef_text(conn) -> str:
    msgdef = conn.msgdef
    return getattr(msgdef, 'data', msgdef) or ''


def ends_with_run_id(definition: str) -> bool:
    """Whether a ros2msg definition's own part ends with the field ``uint64 run_id`` (its
    CDR payload then ends with the 8 bytes of the run id)."""
    own = definition.split('\n===')[0]
    fields = [line.split('#')[0].split() for line in own.splitlines()]
    fields = [f for f in fields if len(f) >= 2 and '=' not in f[1]]
    return bool(fields) and fields[-1][:2] == ['uint64', 'run_id']


def digests(bag: Path, topics: tuple[str, ...] = SIMULATED,
            namespace: str = '/unicycle') -> dict[str, tuple[int, str]]:
    """``{topic: (count, sha256 of the concatenated payloads)}`` (de-duplicated by stamp
    order as recorded; repeats of a lockstep step are recorded once by the recorder)."""
    import dataclasses

    from rosbags.highlevel import AnyReader

    wanted = {t if t.startswith('/') else f'{namespace}/{t}' for t in topics}
    hashes = {t: hashlib.sha256() for t in wanted}
    counts = dict.fromkeys(wanted, 0)
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        masked = {c.topic: ends_with_run_id(_msgdef_text(c)) for c in conns}
        for conn, _t, raw in reader.messages(connections=conns):
            # re-serialized (run_id 0): the CDR padding is not content (a reused
            # serialization buffer leaves stale bytes there, e.g. part of the previous
            # message's run id when a string field changed length)
            msg = reader.deserialize(bytes(raw), conn.msgtype)
            if masked[conn.topic]:
                msg = dataclasses.replace(msg, run_id=0)
            payload = bytes(reader.typestore.serialize_cdr(msg, conn.msgtype))
            hashes[conn.topic].update(payload)
            counts[conn.topic] += 1
    return {t: (counts[t], hashes[t].hexdigest()) for t in sorted(wanted)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('bag', type=Path)
    ap.add_argument('--topics', default=','.join(SIMULATED))
    ap.add_argument('--json', type=Path, default=None, help='also write the digests here')
    ap.add_argument('--compare', type=Path, default=None,
                    help='a JSON file of earlier digests: exit 1 when any of its topics '
                         'differs (topics it lacks are listed, not compared)')
    args = ap.parse_args(argv)
    got = digests(args.bag, tuple(t for t in args.topics.split(',') if t))
    for topic, (count, digest) in got.items():
        print(f'{topic:40s} {count:6d}  {digest}')
    if args.json:
        args.json.write_text(json.dumps(got, indent=1, sort_keys=True))
    if args.compare:
        old = {k: tuple(v) for k, v in json.loads(args.compare.read_text()).items()}
        bad = sorted(t for t in old if old[t] != got.get(t))
        new = sorted(set(got) - set(old))       # topics the earlier digests did not have
        if new:
            print(f'not in {args.compare}: {", ".join(new)}')
        print('identical' if not bad else f'DIFFERENT: {", ".join(bad)}')
        return 1 if bad else 0
    return 0


if __name__ == '__main__':
    sys.exit(main())
