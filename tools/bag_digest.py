#!/usr/bin/env python3
"""Digest of a bag's message payloads, per topic: is a run bit-identical to another?

``python tools/bag_digest.py <bag dir> [--topics truth,imu,...] [--json out.json]``

Reads the raw CDR payloads with rosbags (independent of our writer), in log-time order per
topic, and prints ``topic  count  sha256``.  Lockstep runs with the same seed must give the
same digests for every simulated topic before and after a refactor (``/diagnostics`` and the
recorder's bookkeeping carry wall-clock values and differ from run to run).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

#: the topics whose payloads are a pure function of the scenario and seed
SIMULATED = ('truth', 'imu', 'joint_states', 'setpoint', 'wheel/torque_cmd',
             'lateral/torque_gs', 'turntable/torque_cmd', 'friction/state', '/clock')


def digests(bag: Path, topics: tuple[str, ...] = SIMULATED,
            namespace: str = '/unicycle') -> dict[str, tuple[int, str]]:
    """``{topic: (count, sha256 of the concatenated payloads)}`` (de-duplicated by stamp
    order as recorded; repeats of a lockstep step are recorded once by the recorder)."""
    from rosbags.rosbag2 import Reader

    wanted = {t if t.startswith('/') else f'{namespace}/{t}' for t in topics}
    hashes = {t: hashlib.sha256() for t in wanted}
    counts = dict.fromkeys(wanted, 0)
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, _t, raw in reader.messages(connections=conns):
            hashes[conn.topic].update(bytes(raw))
            counts[conn.topic] += 1
    return {t: (counts[t], hashes[t].hexdigest()) for t in sorted(wanted)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('bag', type=Path)
    ap.add_argument('--topics', default=','.join(SIMULATED))
    ap.add_argument('--json', type=Path, default=None, help='also write the digests here')
    ap.add_argument('--compare', type=Path, default=None,
                    help='a JSON file of earlier digests: exit 1 when any differs')
    args = ap.parse_args(argv)
    got = digests(args.bag, tuple(t for t in args.topics.split(',') if t))
    for topic, (count, digest) in got.items():
        print(f'{topic:40s} {count:6d}  {digest}')
    if args.json:
        args.json.write_text(json.dumps(got, indent=1, sort_keys=True))
    if args.compare:
        old = {k: tuple(v) for k, v in json.loads(args.compare.read_text()).items()}
        bad = sorted(t for t in set(old) | set(got) if old.get(t) != got.get(t))
        print('identical' if not bad else f'DIFFERENT: {", ".join(bad)}')
        return 1 if bad else 0
    return 0


if __name__ == '__main__':
    sys.exit(main())
