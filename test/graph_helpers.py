"""Helpers of the graph tests."""

import os
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / 'config'


#: added to every test's ROS_DOMAIN_ID, so that two test sessions on one machine (two
#: checkouts, CI beside a developer) do not hear each other: ``UNICYCLE_TEST_DOMAIN_OFFSET``.
DOMAIN_OFFSET = int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))


def offset_domain(domain: int) -> int:
    """The ROS domain of a test that asks for ``domain`` (plus :data:`DOMAIN_OFFSET`)."""
    out = domain + DOMAIN_OFFSET
    if not 0 <= out <= 232:
        raise ValueError(f'ROS_DOMAIN_ID {out} (test domain {domain} + '
                         f'UNICYCLE_TEST_DOMAIN_OFFSET {DOMAIN_OFFSET}) is outside [0, 232]')
    return out


def short_straight(tmp_path: Path, name: str, seconds: float) -> Path:
    """A copy of the ``straight`` scenario (1 deg of initial roll, no setpoint change) named
    ``name`` and ``seconds`` long, written to ``tmp_path/<name>.yaml``."""
    text = (CONFIG / 'scenarios' / 'straight.yaml').read_text()
    for part in ('duration: 30.0', 'name: straight', 'held for 30 s'):
        assert part in text, part
    path = tmp_path / f'{name}.yaml'
    path.write_text(text.replace('duration: 30.0', f'duration: {seconds}')
                    .replace('name: straight', f'name: {name}')
                    .replace('held for 30 s', f'held for {seconds:g} s'))
    return path


def graph_env(domain: int) -> dict[str, str]:
    """Environment of one test's graph: its own domain, localhost discovery."""
    return {'ROS_DOMAIN_ID': str(offset_domain(domain)),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}


def bag_truth(bag_dir) -> np.ndarray:
    """``/unicycle/truth`` of a bag, read with rosbags: rows (stamp [ns], roll, pitch,
    heading, roll rate, yaw rate, wheel speed, turntable speed, x, y)."""
    with AnyReader([Path(bag_dir)]) as reader:
        conns = [c for c in reader.connections if c.topic == '/unicycle/truth']
        rows = []
        for conn, _stamp, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            rows.append((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.roll, m.pitch,
                         m.heading, m.roll_rate, m.yaw_rate, m.wheel_speed, m.turntable_speed,
                         m.x, m.y))
    return np.array(rows, dtype=float)


def inprocess_truth(run) -> np.ndarray:
    """The same rows from an in-process run."""
    return np.array([(s, t.roll, t.pitch, t.heading, t.roll_rate, t.yaw_rate, t.wheel_speed,
                      t.turntable_speed, t.x, t.y)
                     for s, t in zip(run.stamps_ns, run.truth)], dtype=float)


def kill_when_stepping(run_dir, victim: str, marks: dict, steps: int = 20, timeout=60.0):
    """An ``on_started`` for :func:`unicycle_bringup.graph_runner.run_graph`: once the time
    source's run report (in ``run_dir``) shows ``steps`` steps, kill -9 ``victim``;
    ``marks['kill']`` is when, ``marks['named']`` when the report said the run had ended
    (``time.monotonic`` seconds)."""
    import signal
    import threading
    import time

    from unicycle_scenario.report import read_run_report

    def on_started(procs):
        def killer():
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                report = read_run_report(run_dir)
                if report is not None and report.status != 'starting' \
                        and (report.finished or report.steps >= steps):
                    break
                time.sleep(0.02)
            procs[victim].send_signal(signal.SIGKILL)
            marks['kill'] = time.monotonic()
            while time.monotonic() < deadline:
                report = read_run_report(run_dir)
                if report is not None and report.exit_code is not None:
                    marks['named'] = time.monotonic()
                    return
                time.sleep(0.01)
        threading.Thread(target=killer, daemon=True).start()
    return on_started


def wait_operator_matched(run_dir, stop, *publishers, readers: int = 2,
                          timeout: float = 90.0) -> None:
    """Wait, in an operator's thread, until the graph steps (its run report no longer says
    ``starting``) and each of ``publishers`` is matched by ``readers`` subscriptions (the
    commander and the recorder: a DDS match can take seconds on a loaded machine), or
    ``stop`` is set, or ``timeout`` [s] has passed."""
    import time

    from unicycle_scenario.report import read_run_report

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not stop.is_set():
        report = read_run_report(run_dir)
        if report is not None and report.status != 'starting' and \
                all(p.get_subscription_count() >= readers for p in publishers):
            return
        time.sleep(0.05)


def run_graph_with_operator(run_dir, params, domain: int, operator, *args, timeout=180.0):
    """:func:`unicycle_bringup.graph_runner.run_graph` of the default params files on test
    domain ``domain``, with ``operator(run_dir, stop, *args)`` in a thread started once the
    nodes are spawned (it waits for readiness itself); ``stop`` is set and the thread
    joined when the run has ended."""
    import threading

    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.locate import default_params_files

    stop = threading.Event()
    thread = threading.Thread(target=operator, args=(run_dir, stop, *args), daemon=True)
    try:
        return run_graph(default_params_files(), run_dir, params, env=graph_env(domain),
                         timeout=timeout, on_started=lambda _procs: thread.start())
    finally:
        stop.set()
        if thread.is_alive():
            thread.join(timeout=20)


class ClockListener:
    """The graph's steps as a bystander hears them (a subscriber only, no publisher on the
    graph's topics): when each ``/clock`` arrived (``arrivals``, ``time.monotonic``) and
    its stamp (``stamps`` [ns]).

    :param domain: the ROS domain (already offset: :func:`offset_domain`)
    """

    def __init__(self, domain: int) -> None:
        import threading
        import time

        import rclpy
        from rosgraph_msgs.msg import Clock

        from unicycle_ros.qos import CLOCK_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('clock_listener', context=self.context)
        self.arrivals: list[float] = []
        self.stamps: list[int] = []

        def heard(msg: Clock) -> None:
            self.arrivals.append(time.monotonic())
            self.stamps.append(msg.clock.sec * 10**9 + msg.clock.nanosec)

        self.node.create_subscription(Clock, '/clock', heard, CLOCK_QOS)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy.executors import SingleThreadedExecutor

        executor = SingleThreadedExecutor(context=self.context)
        executor.add_node(self.node)
        while not self._stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    def wait_for_stamp(self, stamp_ns: int, stop, timeout: float = 60.0) -> bool:
        """Wait until a ``/clock`` stamped at least ``stamp_ns`` has been heard (``True``),
        ``stop()`` is true or ``timeout`` [s] has passed (``False``)."""
        import time

        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not stop():
            if self.stamps and self.stamps[-1] >= stamp_ns:
                return True
            time.sleep(0.005)
        return False

    def close(self) -> None:
        import rclpy

        self._stop.set()
        self._thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
