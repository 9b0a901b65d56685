"""The graph runner: every node its own process, one scenario, a verdict.

This is the engine of ``make run`` and of the graph tests (the ROS 2 CLI and ``launch``
are not available on PyPI; the launch file in ``launch/`` starts the same graph on a
machine that has them).  It

1. validates the scenario and the params files (a malformed file stops here, exit 2),
2. writes ``run_params.yaml`` into the run directory (the scenario's duration, seed,
   initial condition, the participants, the recorder's output), so that a run is fully
   described by its params files, which the recorder embeds in the bag,
3. starts the processes of the graph (:attr:`unicycle_scenario.graph.Graph.start_order`:
   recorder first, the time source last) as separate processes
   (``--ros-args -r __ns:=/unicycle --params-file ...``), logs in ``<run>/logs/``,
4. waits for the time source to end the run, reports any node that dies by name; it
   learns that stepping started, and how the run went, from the time source's run report
   (:func:`unicycle_scenario.report.read_run_report` on the run directory), not from logs,
5. stops every node with SIGINT (the recorder closes the bag), SIGKILL after a grace time.

SIGINT and SIGTERM to the runner mean the same: the run is stopped as in 5. (the bag is
closed, no process is left) and :attr:`GraphResult.interrupted` names the signal; a
second signal while stopping is ignored.  Nodes die with their runner even when it is
killed (SIGKILL): each child asks the kernel for SIGTERM when its parent dies
(``prctl(PR_SET_PDEATHSIG)``, Linux) and runs in its own session (a terminal's Ctrl-C
reaches only the runner, which stops the nodes in order).

:func:`pick_domain` chooses a free ``ROS_DOMAIN_ID`` for a run that was given none.  Runs
never destroy each other: a run holds its domain's lock (:class:`DomainLock`) while its
nodes live, and a second run on this host given the same domain refuses before any of its
nodes joins (:func:`hold_domain`, :class:`DomainBusy`) -- the graph already stepping there
goes on undisturbed, and neither bag holds a message of the other run.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from unicycle_lockstep.parent_death import die_with_parent
from unicycle_lockstep.readiness import startup_trace
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph, NodeSpec
from unicycle_scenario.locate import dds_environment, node_environment
from unicycle_scenario.report import REPORT_FILE, RunReport, read_run_report
from unicycle_scenario.run_params import write_run_params
from unicycle_scenario.security import enclave
from unicycle_scenario.topics import NAMESPACE

__all__ = ['GRAPH', 'GraphResult', 'run_graph', 'find_executable', 'pick_domain', 'DomainLock',
           'DomainBusy', 'hold_domain', 'DOMAIN_HANDED_DOWN_ENV', 'RunInterrupted']

#: the default graph's processes in start order (``DEFAULT_GRAPH.start_order``: the
#: recorder first, the time source, which starts the clock, last)
GRAPH: tuple[NodeSpec, ...] = DEFAULT_GRAPH.start_order


@dataclass
class GraphResult:
    """Outcome of one graph run.

    ``plant_exit`` is the exit status of the time source (the plant in the default graph).
    """

    plant_exit: int | None
    exit_codes: dict[str, int | None]
    died: list[str] = field(default_factory=list)
    wall_time: float = 0.0
    run_dir: Path = Path('.')
    bag_dir: Path | None = None
    message: str = ''
    #: CPU time [s] (user + system) of each process, last sampled while the plant ran
    #: (every ~50 ms; Linux ``/proc``, empty elsewhere) -- where a run's time goes.
    cpu_time: dict[str, float] = field(default_factory=dict)
    #: the same, sampled when the time source's report said that stepping started
    #: (start-up excluded: ``cpu_time - cpu_time_started`` is the cost of the run itself)
    cpu_time_started: dict[str, float] = field(default_factory=dict)
    #: the time source's last run report (``None`` when it wrote none)
    report: RunReport | None = None
    #: the signal (SIGINT, SIGTERM) that stopped the run, ``None`` when none did
    interrupted: int | None = None

    @property
    def real_time_factor(self) -> float:
        """Simulated time / wall time of the stepping, as the time source measured it
        (NaN without a final report)."""
        return self.report.real_time_factor if self.report is not None else float('nan')

    @property
    def logs(self) -> Path:
        """Directory of the nodes' logs."""
        return self.run_dir / 'logs'


def find_executable(package: str, executable: str) -> Path:
    """``<prefix>/lib/<package>/<executable>`` on ``AMENT_PREFIX_PATH`` (as ``ros2 run``)."""
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = Path(prefix) / 'lib' / package / executable
        if prefix and path.is_file():
            return path
    raise FileNotFoundError(f'executable {executable!r} of package {package!r} not found on '
                            'AMENT_PREFIX_PATH (is the workspace built and sourced?)')


_CLOCK_TICKS = os.sysconf('SC_CLK_TCK') if hasattr(os, 'sysconf') else 100


def process_cpu_time(pid: int) -> float | None:
    """User + system CPU time [s] of a live process, from ``/proc/<pid>/stat``.

    :returns: ``None`` when the process is gone or ``/proc`` is not there.
    """
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    # the command name (field 2) is in parentheses and may hold spaces
    fields = stat[stat.rindex(')') + 2:].split()
    return (int(fields[11]) + int(fields[12])) / _CLOCK_TICKS   # utime, stime (fields 14, 15)


def _report(run_dir: Path) -> RunReport | None:
    """The run report in ``run_dir``, ``None`` when there is none (yet) or it is not one."""
    try:
        return read_run_report(run_dir)
    except (OSError, ValueError):
        return None


class RunInterrupted(Exception):
    """SIGINT or SIGTERM reached the runner (:attr:`signum`)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@contextlib.contextmanager
def _signals_interrupt() -> Iterator[dict[str, int]]:
    """SIGINT and SIGTERM raise :class:`RunInterrupted` once, later ones are recorded only
    (the stop that follows is not cut short).  Outside the main thread: no change."""
    state: dict[str, int] = {}
    if threading.current_thread() is not threading.main_thread():
        yield state
        return

    def handler(signum: int, _frame: object) -> None:
        if 'signum' in state or 'stopping' in state:
            return
        state['signum'] = signum
        raise RunInterrupted(signum)

    old = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield state
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def _die_with_parent(parent: int) -> Callable[[], None]:
    """A ``preexec_fn``: SIGTERM when the parent dies (:func:`die_with_parent`); exit at
    once when it died already (between fork and the request)."""
    def preexec() -> None:
        die_with_parent(parent, orphaned=lambda: os._exit(1))
    return preexec


#: RTPS port mapping (the DDS interoperability spec, every vendor's default): domain d
#: uses the UDP ports ``PORT_BASE + DOMAIN_GAIN * d`` ... ``+ DOMAIN_GAIN - 1``
PORT_BASE, DOMAIN_GAIN = 7400, 250
#: domains :func:`pick_domain` tries (above 101 the ports reach Linux's ephemeral range)
DOMAIN_CANDIDATES = range(0, 102)
_LOCK_DIR = Path(os.environ.get('TMPDIR', '/tmp'))


def bound_udp_ports() -> set[int]:
    """Local UDP ports bound on this host (``/proc/net/udp``, ``udp6``; empty elsewhere)."""
    ports: set[int] = set()
    for table in ('/proc/net/udp', '/proc/net/udp6'):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local = line.split()[1]                     # address:port, hex
            ports.add(int(local.rsplit(':', 1)[1], 16))
    return ports


def domain_in_use(domain: int, ports: set[int] | None = None) -> bool:
    """Some DDS participant on this host uses ``domain``: a UDP port of the domain's RTPS
    range is bound (discovery and user traffic ports of every participant)."""
    ports = bound_udp_ports() if ports is None else ports
    low = PORT_BASE + DOMAIN_GAIN * domain
    return any(low <= p < low + DOMAIN_GAIN for p in ports)


#: the domain locks this process holds (a run given a domain its caller picked reuses it)
_HELD: dict[int, DomainLock] = {}
#: the domains a run of this process is on now
_RUNNING: set[int] = set()


class DomainLock:
    """An exclusive ``flock`` on ``$TMPDIR/unicycle-ros-domain-<d>.lock`` held for a run:
    two runners starting at once never pick the same domain, and a run given a domain that
    another run holds refuses (:func:`hold_domain`).  The file holds the holder's PID.
    Released on :meth:`release` or when the process ends (the kernel drops the lock).

    :raises OSError: when another process holds it
    """

    def __init__(self, domain: int) -> None:
        self.domain = domain
        self.path = _LOCK_DIR / f'unicycle-ros-domain-{domain}.lock'
        self._file = open(self.path, 'a+')  # noqa: SIM115 - held until release()
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._file.close()
            raise
        self._file.truncate(0)
        self._file.write(f'{os.getpid()}\n')
        self._file.flush()
        _HELD[domain] = self

    def release(self) -> None:
        if not self._file.closed:
            self._file.close()
        if _HELD.get(self.domain) is self:
            del _HELD[self.domain]


class DomainBusy(RuntimeError):
    """Another run on this host holds the ``ROS_DOMAIN_ID`` this run was given."""


def _holder(domain: int) -> int | None:
    """PID written in the domain's lock file (``None``: unreadable)."""
    try:
        return int((_LOCK_DIR / f'unicycle-ros-domain-{domain}.lock').read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


#: environment variable: the domain whose lock the parent process holds for this one (a
#: session that picked the domain and starts the runner in it, ``make teleop``)
DOMAIN_HANDED_DOWN_ENV = 'UNICYCLE_DOMAIN_HANDED_DOWN'


def hold_domain(domain: int) -> DomainLock | None:
    """Lock ``domain`` for a run before any node starts.

    :returns: the new lock (the caller releases it), ``None`` when this process holds it
        already, or its parent does and handed it down (:data:`DOMAIN_HANDED_DOWN_ENV`)
    :raises DomainBusy: when another run holds it, naming its PID
    """
    if domain in _RUNNING:
        raise _busy(domain, os.getpid())
    if domain in _HELD:
        return None
    try:
        return DomainLock(domain)
    except OSError:
        holder = _holder(domain)
        if holder is not None and holder == os.getppid() \
                and os.environ.get(DOMAIN_HANDED_DOWN_ENV) == str(domain):
            return None
        raise _busy(domain, holder) from None


def _busy(domain: int, holder: int | None) -> DomainBusy:
    return DomainBusy(
        f'ROS_DOMAIN_ID {domain} is in use by another run on this host (runner PID '
        f'{holder if holder is not None else "unknown"}): this run refuses before any of '
        'its nodes joins, so that the graph there goes on undisturbed; give another '
        'domain, or none to take a free one')


def pick_domain(candidates: Iterable[int] = DOMAIN_CANDIDATES) -> DomainLock:
    """The first free ``ROS_DOMAIN_ID``, locked for this run.

    "Free": no UDP port of its RTPS port range is bound on this host (no DDS participant
    of any process -- another run, ``ros2`` tools, other ROS software -- uses it) and no
    other runner holds its lock.  Domain 0 first, so that a single run is on the ROS
    tools' default domain.  Participants on other hosts are not seen (the graph stays on
    loopback by default: ``config/dds/fastdds_localhost.xml``).

    :raises RuntimeError: when every candidate is taken
    """
    ports = bound_udp_ports()
    for domain in candidates:
        if domain_in_use(domain, ports):
            continue
        try:
            return DomainLock(domain)
        except OSError:
            continue
    raise RuntimeError('no free ROS_DOMAIN_ID in '
                       f'{min(candidates, default=0)}..{max(candidates, default=0)}')


def security_args(spec: NodeSpec, env: Mapping[str, str]) -> list[str]:
    """``--enclave /unicycle/<node>`` when SROS2 is on (``ROS_SECURITY_ENABLE=true``): each
    node runs in its own enclave, whose permissions
    :mod:`unicycle_scenario.security` generates from the topology (docs/design.md#security);
    nothing otherwise."""
    if env.get('ROS_SECURITY_ENABLE', '').strip().lower() != 'true':
        return []
    return ['--enclave', enclave(spec)]


def _stop(procs: Mapping[str, subprocess.Popen], grace: float, first: str | None = None) -> None:
    """SIGINT to ``first`` (the time source), and once it has ended, to the others; SIGKILL
    to whatever still runs ``grace`` seconds after the start.  The time source goes first:
    signalled together, a node that left before the time source had handled its own signal
    was judged gone (``stalled`` instead of ``interrupted``), and the recorder is still
    there to take the time source's last status."""
    deadline = time.monotonic() + grace
    groups = ([proc for name, proc in procs.items() if name == first],
              [proc for name, proc in procs.items() if name != first])
    for group in groups:
        for proc in group:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in group:
            try:
                proc.wait(timeout=max(0.05, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def run_graph(params_files: Sequence[Path], run_dir: Path,
              node_params: Mapping[str, Mapping[str, object]],
              nodes: Iterable[NodeSpec] | None = None, timeout: float = 600.0,
              env: Mapping[str, str] | None = None,
              on_started=None, graph: Graph = DEFAULT_GRAPH) -> GraphResult:
    """Run the graph until its time source ends the run.

    :param params_files: params YAML files given to every node, in order.
    :param run_dir: directory of this run (created); logs go to ``run_dir/logs``.
    :param node_params: per-node parameters of this run, written to
        ``run_dir/run_params.yaml`` and given last (they override).
    :param nodes: the processes to start (default: ``graph.start_order``; the time
        source must be among them).
    :param timeout: wall-clock limit [s] for the whole run.
    :param env: extra environment (e.g. ``ROS_DOMAIN_ID``).
    :param on_started: called with ``{name: Popen}`` once every process started (tests
        use it to kill a participant mid-run).
    :param graph: the graph whose time source ends the run.
    :raises DomainBusy: when another run on this host holds the domain (``env``'s, else the
        environment's ``ROS_DOMAIN_ID``, else 0): nothing is started
    """
    domain_text = ((env or {}).get('ROS_DOMAIN_ID') or os.environ.get('ROS_DOMAIN_ID')
                   or '0').strip()
    try:
        domain = int(domain_text)
    except ValueError:
        raise ValueError(f'ROS_DOMAIN_ID = {domain_text!r}: expected an integer in '
                         '0..232') from None
    lock = hold_domain(domain)
    _RUNNING.add(domain)
    try:
        return _run_graph(params_files, run_dir, node_params, nodes, timeout, env,
                          on_started, graph)
    finally:
        _RUNNING.discard(domain)
        if lock is not None:
            lock.release()


def _run_graph(params_files: Sequence[Path], run_dir: Path,
               node_params: Mapping[str, Mapping[str, object]],
               nodes: Iterable[NodeSpec] | None, timeout: float,
               env: Mapping[str, str] | None,
               on_started, graph: Graph) -> GraphResult:
    run_dir.mkdir(parents=True, exist_ok=True)
    logs = run_dir / 'logs'
    logs.mkdir(exist_ok=True)
    (run_dir / REPORT_FILE).unlink(missing_ok=True)     # a report is this run's only
    run_params = write_run_params(run_dir / 'run_params.yaml', node_params)
    files = [str(p) for p in params_files] + [str(run_params)]
    penv = dict(os.environ)
    penv['PYTHONUNBUFFERED'] = '1'
    if env:
        penv.update(env)
    # loopback only unless told otherwise (config/dds/fastdds_localhost.xml)
    penv.update(dds_environment(penv.get('UNICYCLE_DDS_PROFILE')))
    penv.update(node_environment())      # single-threaded BLAS (start-up time)
    if env and 'ROS_AUTOMATIC_DISCOVERY_RANGE' in env:
        penv['ROS_AUTOMATIC_DISCOVERY_RANGE'] = env['ROS_AUTOMATIC_DISCOVERY_RANGE']
    procs: dict[str, subprocess.Popen] = {}
    handles = []
    died: list[str] = []
    message = ''
    wall = 0.0
    cpu: dict[str, float] = {}
    cpu_started: dict[str, float] = {}
    nodes = list(graph.start_order if nodes is None else nodes)
    master = graph.time_source.name
    report: RunReport | None = None
    interrupted: int | None = None
    start = time.monotonic()
    startup_trace('runner', '', start)       # make bench's start-up block (no-op unset)
    parent = os.getpid()
    with _signals_interrupt() as caught:
        try:
            for spec in nodes:
                exe = find_executable(spec.package, spec.executable)
                args = [str(exe), '--ros-args', '-r', f'__ns:={NAMESPACE}', '-r',
                        f'__node:={spec.name}', *security_args(spec, penv)]
                for f in files:
                    args += ['--params-file', f]
                log = open(logs / f'{spec.name}.log', 'wb')  # noqa: SIM115 - closed below
                handles.append(log)
                startup_trace('spawn', spec.name)
                procs[spec.name] = subprocess.Popen(
                    args, stdout=log, stderr=subprocess.STDOUT, env=penv,
                    start_new_session=True, preexec_fn=_die_with_parent(parent))
            if on_started is not None:
                on_started(procs)
            time_source = procs[master]
            while time_source.poll() is None:
                for name, proc in procs.items():
                    used = process_cpu_time(proc.pid)
                    if used is not None:
                        cpu[name] = used
                    code = proc.poll()
                    if name != master and code is not None and name not in died:
                        died.append(name)
                if not cpu_started:
                    report = _report(run_dir)
                    if report is not None and report.status != 'starting':
                        cpu_started = dict(cpu)
                if time.monotonic() - start > timeout:
                    message = f'run exceeded the {timeout:.0f} s wall-clock limit'
                    break
                time.sleep(0.05)
            wall = time.monotonic() - start
            for name, proc in procs.items():
                if name != master and proc.poll() is not None and name not in died:
                    died.append(name)
        except RunInterrupted as stop:
            interrupted = stop.signum
            wall = time.monotonic() - start
            message = f'interrupted by {signal.Signals(stop.signum).name}'
        finally:
            caught['stopping'] = 1
            _stop(procs, grace=10.0, first=master)
            for h in handles:
                h.close()
    codes = {name: proc.returncode for name, proc in procs.items()}
    report = _report(run_dir) or report
    if died and interrupted is None:
        message = (message + '; ' if message else '') + 'node(s) died during the run: ' + \
            ', '.join(f'{n} (exit {codes[n]})' for n in died)
    bag = node_params.get('recorder', {}).get('recorder', {})
    bag_dir = Path(bag['output_dir']) if isinstance(bag, dict) and 'output_dir' in bag else None
    return GraphResult(plant_exit=codes.get(master), exit_codes=codes, died=died,
                       wall_time=wall, run_dir=run_dir, bag_dir=bag_dir, message=message,
                       cpu_time=cpu, cpu_time_started=cpu_started, report=report,
                       interrupted=interrupted)
