"""Operator-input latency: from a ``setpoint_in`` message to the setpoint that follows it.

A bench measurement, not a test (it depends on the machine and its load).  Runs the graph
in realtime mode (scenario ``teleop``), and from a foreign rclpy participant publishes
absolute heading demands on ``setpoint_in`` alternating between two headings every
``interval`` seconds; for each it measures the wall time [ms] from ``publish()`` to the
first ``setpoint`` message whose heading has moved toward the new demand.  The commander
answers on its 18.2 Hz timer, so the latency is DDS delivery plus up to one period
(54.9 ms) plus DDS delivery.

``python -m unicycle_bench.bench_teleop [--samples 20] [--domain-id N]``
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ['measure_latency', 'main']


def _operator(samples: int, interval: float, domain: int, run_dir: Path,
              out: list[float], stop: threading.Event) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from unicycle_msgs.msg import Setpoint
    from unicycle_ros.qos import qos_for
    from unicycle_scenario import topics as T
    from unicycle_scenario.report import read_run_report

    while not stop.is_set():
        report = read_run_report(run_dir)
        if report is not None and report.status != 'starting':
            break
        time.sleep(0.05)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('latency_probe', namespace=T.NAMESPACE, context=ctx)
    seen: list[tuple[float, float]] = []

    def on_setpoint(msg: Any) -> None:
        seen.append((time.monotonic(), float(msg.heading)))

    node.create_subscription(Setpoint, T.SETPOINT, on_setpoint, qos_for(T.SETPOINT))
    pub = node.create_publisher(Setpoint, T.SETPOINT_IN, 10)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        for i in range(samples):
            if stop.is_set():
                break
            target = 0.3 if i % 2 == 0 else 0.0
            last = seen[-1][1] if seen else 0.0
            n0 = len(seen)
            t_pub = time.monotonic()
            end = t_pub + interval
            while time.monotonic() < end:
                pub.publish(Setpoint(wheel_speed=3.0, heading=target))
                executor.spin_once(timeout_sec=0.01)
                hit = next((t for t, h in seen[n0:] if abs(h - target) < abs(last - target)
                            - 1e-9), None)
                if hit is not None:
                    out.append((hit - t_pub) * 1e3)
                    break
            while time.monotonic() < end:         # let the ramp finish
                pub.publish(Setpoint(wheel_speed=3.0, heading=target))
                executor.spin_once(timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        stop.set()


def measure_latency(samples: int = 20, interval: float = 2.5,
                    domain: int | None = None) -> np.ndarray:
    """Latencies [ms] of ``samples`` heading demands in one realtime run."""
    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.locate import default_params_files, find_scenario
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_scenario.spec import load_scenario

    domain = int(os.environ.get('ROS_DOMAIN_ID', '0')) if domain is None else domain
    scenario = load_scenario(find_scenario('teleop'))
    scenario = dataclasses.replace(scenario, duration=samples * interval + 6.0)
    out: list[float] = []
    stop = threading.Event()
    with tempfile.TemporaryDirectory(prefix='bench_teleop_') as tmp:
        run_dir = Path(tmp)
        graph = build_graph(record=False)
        params = graph_node_params(scenario, run_dir, mode='realtime', record=False,
                                   graph=graph)
        probe = threading.Thread(target=_operator,
                                 args=(samples, interval, domain, run_dir, out, stop),
                                 daemon=True)
        probe.start()
        try:
            run_graph(default_params_files(), run_dir, params, graph=graph,
                      env={'ROS_DOMAIN_ID': str(domain)},
                      timeout=scenario.duration + 120)
        finally:
            stop.set()
            probe.join(timeout=10)
    return np.array(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--samples', type=int, default=20)
    ap.add_argument('--domain-id', type=int, default=None)
    args = ap.parse_args(argv)
    lat = measure_latency(args.samples, domain=args.domain_id)
    if lat.size == 0:
        print('bench_teleop: no latency sample (did the graph run?)', file=sys.stderr)
        return 1
    print(f'setpoint_in -> setpoint latency over {lat.size} demands: median '
          f'{np.median(lat):.1f} ms, p95 {np.percentile(lat, 95):.1f} ms, max {lat.max():.1f} ms')
    return 0


if __name__ == '__main__':
    sys.exit(main())
