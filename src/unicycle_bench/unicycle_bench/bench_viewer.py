"""The live viewer's cost on the lockstep graph: its real-time factor with and without it.

The full graph (recorder on, EventsExecutor) runs the bench's scenario flat out, in
interleaved rounds: without the viewer; with it and no client (nothing is forwarded); with
it and a Foxglove protocol client (:func:`unicycle_bag.viewer_client.capture`, in a thread
of this process) subscribed to every channel for the whole run -- the viewer forwarding
everything, the worst case.  The rows are the medians, their ratio to the run without,
the viewer's CPU time per simulated step, and what the client received (the viewer drops
the oldest messages of a client that falls behind: ``viewer.backlog``; the graph never
waits for it).  Machine- and load-dependent: no test
asserts these figures.

``python -m unicycle_bench.bench_viewer [--repeat 3] [--scenario default] [--out DIR]``
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import socket
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

__all__ = ['ViewerCost', 'bench_viewer', 'format_viewer', 'main']


@dataclasses.dataclass(frozen=True)
class ViewerCost:
    """The figures of the row.

    :param rtf_without: real-time factors of the runs without the viewer
    :param rtf_idle: ... with the viewer and no client
    :param rtf_with: ... with the viewer and one client
    :param idle_cpu_ms: the viewer's CPU time per simulated step [ms] without a client
    :param viewer_cpu_ms: the viewer's CPU time per simulated step [ms] with the client
    :param received: messages the client received, per run
    :param steps: steps of each run
    :param load_before: load average before the block
    :param load_after: ... after it
    """

    rtf_without: list[float]
    rtf_idle: list[float]
    rtf_with: list[float]
    idle_cpu_ms: list[float]
    viewer_cpu_ms: list[float]
    received: list[int]
    steps: int
    load_before: str
    load_after: str


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return int(s.getsockname()[1])


def bench_viewer(files, scenario, workdir: Path, domain: int, repeat: int = 3) -> ViewerCost:
    """``repeat`` interleaved pairs of runs (the order reversed every other pair)."""
    from unicycle_bag.viewer_client import capture

    from .bench import _sample_rate, bench_graph
    from .bench_ceiling import load_average

    before = load_average()
    without: list[float] = []
    idle: list[float] = []
    with_viewer: list[float] = []
    idle_cpu: list[float] = []
    cpu: list[float] = []
    received: list[int] = []
    steps = round(scenario.duration * _sample_rate(files))
    kinds = ('without', 'idle', 'client')
    for i in range(repeat):
        for kind in (kinds if i % 2 == 0 else kinds[::-1]):
            label = f'viewer {kind} {i}'
            if kind == 'without':
                rtf, _ = bench_graph(files, scenario, label, False, True, 'events', domain,
                                     workdir)
                without.append(rtf)
                continue
            port = _free_port()
            if kind == 'idle':
                rtf, per_step = bench_graph(files, scenario, label, False, True, 'events',
                                            domain, workdir, viewer_port=port)
                idle.append(rtf)
                idle_cpu.append(per_step.get('viewer', float('nan')))
                continue
            stop = threading.Event()
            got: dict[str, int] = {}

            def client(port: int = port, stop: threading.Event = stop,
                       got: dict[str, int] = got) -> None:
                seen = capture(f'ws://127.0.0.1:{port}', seconds=3600.0,
                               connect_timeout=120.0, stop=stop)
                got['n'] = sum(len(v) for v in seen.messages.values())

            thread = threading.Thread(target=client, daemon=True)
            thread.start()
            rtf, per_step = bench_graph(files, scenario, label, False, True, 'events', domain,
                                        workdir, viewer_port=port)
            stop.set()
            thread.join(timeout=30)
            with_viewer.append(rtf)
            cpu.append(per_step.get('viewer', float('nan')))
            received.append(got.get('n', 0))
        print(f'[bench] viewer round {i + 1}/{repeat}: without {without[-1]:.2f}, no client '
              f'{idle[-1]:.2f}, with a client {with_viewer[-1]:.2f} (it got {received[-1]} '
              'messages)', flush=True)
    return ViewerCost(without, idle, with_viewer, idle_cpu, cpu, received, steps, before,
                      load_average())


def format_viewer(cost: ViewerCost) -> list[str]:
    """The markdown block of :func:`bench_viewer`."""
    off = statistics.median(cost.rtf_without)
    rows = [('without the viewer', cost.rtf_without, None),
            ('with the viewer, no client', cost.rtf_idle, cost.idle_cpu_ms),
            ('with the viewer and a client on every channel', cost.rtf_with, cost.viewer_cpu_ms)]
    return ['## Live viewer (Foxglove WebSocket server) on the lockstep graph', '',
            f'Full graph, recorder on, flat out; median of {len(cost.rtf_without)} runs each, '
            f'interleaved; the client is a protocol client in the bench process. Load average '
            f'{cost.load_before} before, {cost.load_after} after.', '',
            '| configuration | real-time factor | of without | viewer CPU per step | runs |',
            '|---|---:|---:|---:|---|',
            *(f'| {name} | {statistics.median(r):.2f}× | '
              f'{100 * statistics.median(r) / off:.0f} % | '
              f'{"–" if c is None else f"{statistics.median(c):.2f} ms"} | '
              f'{", ".join(f"{x:.1f}" for x in r)} |' for name, r, c in rows), '',
            f'The client received {statistics.median(cost.received):.0f} messages per run '
            f'({cost.steps} steps); the viewer drops what a client does not take in time.', '']


def main(argv: list[str] | None = None) -> int:
    """The row alone; prints it and writes ``<out>/bench_viewer.md``."""
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.spec import resolve_scenario

    ap = argparse.ArgumentParser(description=(__doc__ or '').splitlines()[0])
    ap.add_argument('--repeat', type=int, default=3, help='pairs of runs (default 3)')
    ap.add_argument('--scenario', default='default')
    ap.add_argument('--out', type=Path, default=Path('bench/results'))
    args = ap.parse_args(argv)
    domain = int(os.environ.get('UNICYCLE_BENCH_DOMAIN', '42'))
    with tempfile.TemporaryDirectory(prefix='unicycle-bench-viewer-') as tmp:
        cost = bench_viewer(default_params_files(), resolve_scenario(args.scenario), Path(tmp),
                            domain, args.repeat)
    text = '\n'.join([f'# bench_viewer — {time.strftime("%Y-%m-%d %H:%M:%S")}', '',
                      *format_viewer(cost)])
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'bench_viewer.md').write_text(text + '\n', encoding='utf-8')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
