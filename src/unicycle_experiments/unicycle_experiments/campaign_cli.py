"""``campaign``: many in-process runs of a campaign file on a Dask cluster, and their report.

``campaign NAME|PATH [--out DIR] [--scheduler tcp://host:8786] [--workers N] [--resume]
[--record-failures] [--graph-check N] [--report-only] [--write-docs]``

* The campaign (:mod:`unicycle_scenario.campaign`) gives run ``i``'s scenario from the
  campaign seed and ``i`` alone; every run is the in-process runner
  (:func:`unicycle_sim.inprocess.run_inprocess`, bit-identical to the node graph) on a
  Dask worker (:func:`run_task`), judged by
  :func:`unicycle_analysis.campaign_report.run_outcome`.
* Engine: Dask distributed.  Default a ``LocalCluster`` of one single-threaded worker
  process per core (``--workers`` to change); ``--scheduler`` joins an existing cluster
  (``dask scheduler`` / ``dask worker tcp://host:8786`` on machines with the project
  installed and ``tools/env.sh`` sourced).  The params files' text travels with every task,
  so remote workers run this checkout's parameters.
* Results stream to ``<out>/results.csv``: one row per finished run, appended, flushed and
  fsync'ed as it arrives, so a Ctrl-C, a killed worker (Dask re-runs its task elsewhere) or
  a lost machine loses no finished run; ``--resume`` runs only the indices not in the file
  (a last line cut by a kill is dropped).  CSV rather than Parquet: an append-only text
  file is valid after every row and after a kill mid-row, needs no extra dependency and
  reads in any tool; a Parquet file is only readable once its footer is written.
* A progress line on stderr: runs done, failures so far, rate, ETA.
* ``--record-failures``: every failed run again through the whole node graph, recorded
  (the in-process runner writes no bag), in ``<out>/failures/run_<i>/``; ``--graph-check N``
  does the same for ``N`` runs drawn from the campaign seed.  Each graph run must give the
  campaign's row exactly (the same outcome and every metric bit for bit), else exit 1.
* The report (:func:`unicycle_analysis.campaign_report.write_report`): ``<out>/report.md``,
  ``report.json``, ``runs.csv`` (every run as documented), ``failure_rate.png``,
  ``envelope.png``.  A run is judged by the campaign's own ``criteria`` (e.g. recovered
  from the push within a time), else by the base scenario's.
* ``--write-docs``: the same report as the campaign's page ``docs/results/campaigns/
  <name>.md`` (a generated block), its figures and rows there, and the campaign's row of
  ``docs/results/chapter5.md`` (:mod:`unicycle_experiments.campaign_docs`, whose
  ``check_block`` re-derives them).
* ``report.html``: all of it in one self-contained page
  (:func:`unicycle_analysis.report_page.campaign_page`).

Exit status: 0 done, 1 a graph check differed, 2 a malformed file or a campaign directory
of another campaign, 3 runs left undone (interrupted, or errors), 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import math
import os
import socket
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from unicycle_analysis.campaign_report import (
    read_rows,
    result_columns,
    run_outcome,
    write_report,
)
from unicycle_analysis.report_page import campaign_page
from unicycle_experiments.campaign_docs import compensator_notes, write_docs
from unicycle_model.config import ConfigError
from unicycle_scenario.campaign import (
    Campaign,
    RunSpec,
    find_campaign,
    level_specs,
    load_campaign,
    run_spec,
    scenario_of,
)
from unicycle_scenario.locate import PARAMS_FILES, default_params_files
from unicycle_scenario.spec import parse_scenario
from unicycle_sim.inprocess import run_inprocess

__all__ = ['run_task', 'run_settings', 'ResultsFile', 'run_campaign', 'graph_rerun',
           'check_factor_params', 'main']

RESULTS = 'results.csv'


# --------------------------------------------------------------------- one run
def _worker_name() -> str:
    try:
        from distributed import get_worker
        return str(get_worker().name)
    except (ImportError, ValueError):
        return f'{socket.gethostname()}:{os.getpid()}'


def run_task(spec: RunSpec, settings: Mapping[str, Any],
             params: Mapping[str, str]) -> dict[str, Any]:
    """One run on a worker: the scenario and the params files written to a temporary
    directory, run in-process, judged.  Never raises: a problem is the row's ``error``.

    :param spec: the run
    :param settings: ``stop_on_spinup``, ``failure``, ``criteria`` (the campaign's, or None)
    :param params: params file name -> text, in order
    :returns: the results row (factor values, outcome, metrics, wall time, worker)
    """
    start = time.perf_counter()
    row: dict[str, Any] = {'index': spec.index, 'seed': spec.seed, **spec.factors}
    try:
        with tempfile.TemporaryDirectory(prefix='unicycle-campaign-') as tmp:
            d = Path(tmp)
            files = []
            for name, text in params.items():
                (d / name).write_text(text, encoding='utf-8')
                files.append(d / name)
            path = d / 'scenario.yaml'
            path.write_text(spec.scenario_text, encoding='utf-8')
            scenario = parse_scenario(spec.scenario_text, str(path), 'run', path)
            run = run_inprocess(files, scenario)
            row.update(run_outcome(run.series(), scenario, bool(settings['stop_on_spinup']),
                                   tuple(settings['failure']), settings.get('criteria'),
                                   spec.event_time))
            row['error'] = ''
    except Exception as err:  # noqa: BLE001 - the row says what went wrong
        row.update({'outcome': 'error', 'failed': False, 'error': f'{type(err).__name__}: {err}'})
    row['wall_time'] = time.perf_counter() - start
    row['worker'] = _worker_name()
    return row


def run_settings(campaign: Campaign) -> dict[str, Any]:
    """The settings :func:`run_task` judges a run of ``campaign`` with."""
    return {'stop_on_spinup': campaign.stop_on_spinup, 'failure': campaign.failure,
            'criteria': campaign.criteria}


# ------------------------------------------------------------------ the results file
class ResultsFile:
    """``results.csv`` of a campaign directory: rows appended and fsync'ed one by one."""

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = path
        self.columns = list(columns)
        self.rows = read_rows(path)
        if path.exists():
            text = path.read_text(encoding='utf-8')
            header = text.split('\n', 1)[0].split(',') if text else []
            if text and header != self.columns:
                raise ConfigError(f'{path}: its columns are not this campaign\'s '
                                  f'({",".join(header)[:80]}...)')
            if text and not text.endswith('\n'):     # a row cut by a kill
                with path.open('r+', encoding='utf-8') as fh:
                    fh.truncate(text.rfind('\n') + 1)
        self._fh: TextIO = path.open('a', encoding='utf-8', newline='')
        if not self.rows and self._fh.tell() == 0:
            self._line(self.columns)

    def done(self) -> set[int]:
        """Indices with a row that is not an error."""
        return {int(r['index']) for r in self.rows if r['outcome'] != 'error'}

    def _line(self, cells: Sequence[Any]) -> None:
        import csv
        import io
        buf = io.StringIO()
        csv.writer(buf, lineterminator='\n').writerow(cells)
        self._fh.write(buf.getvalue())
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def append(self, row: Mapping[str, Any]) -> None:
        """Write one row (floats as ``repr``: they read back exactly)."""
        self._line([repr(v) if isinstance(v, float) else v for v in
                    (row.get(c, '') for c in self.columns)])
        self.rows.append(dict(row))

    def close(self) -> None:
        self._fh.close()


def final_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per index (the last non-error one), sorted by index; errors dropped."""
    out: dict[int, dict[str, Any]] = {}
    for r in rows:
        if r['outcome'] != 'error':
            out[int(r['index'])] = dict(r)
    return [out[i] for i in sorted(out)]


# --------------------------------------------------------------------- progress
class Progress:
    """One line on a stream: runs done of total, failures, runs/min, ETA."""

    def __init__(self, total: int, done: int, stream: TextIO = sys.stderr) -> None:
        self.total, self.done0, self.done = total, done, done
        self.failures = self.errors = 0
        self.start = time.monotonic()
        self.stream = stream
        self.tty = stream.isatty()
        self._last = -1.0

    def update(self, row: Mapping[str, Any]) -> None:
        self.done += row['outcome'] != 'error'
        self.failures += bool(row['failed'])
        self.errors += row['outcome'] == 'error'
        now = time.monotonic()
        if self.tty or now - self._last >= 5.0 or self.done == self.total:
            self._last = now
            self.show(now)

    def show(self, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        ran = self.done - self.done0
        rate = ran / max(now - self.start, 1e-9)
        left = self.total - self.done
        eta = f'{int(left / rate) // 60}:{int(left / rate) % 60:02d}' if rate > 0 else '?'
        width = 30
        fill = int(width * self.done / self.total) if self.total else width
        text = (f'[{"#" * fill}{"." * (width - fill)}] {self.done}/{self.total} runs, '
                f'{self.failures} failed, {self.errors} errors, {60 * rate:.1f} runs/min, '
                f'ETA {eta}')
        self.stream.write(('\r' + text) if self.tty else text + '\n')
        self.stream.flush()


# ------------------------------------------------------------------ the campaign
def _params_texts(files: Sequence[Path]) -> dict[str, str]:
    return {Path(f).name: Path(f).read_text(encoding='utf-8') for f in files}


def prepare_dir(campaign: Campaign, out: Path, params: Mapping[str, str], resume: bool) -> None:
    """Create the campaign directory (the campaign, base scenario and params files copied),
    or check that an existing one is this campaign's.

    :raises ConfigError: for a directory of another campaign or other parameters, or an
        existing one without ``resume``
    """
    copies = {'campaign.yaml': campaign.raw_text,
              'base_scenario.yaml': campaign.base_path.read_text(encoding='utf-8'),
              **{f'params/{k}': v for k, v in params.items()}}
    if (out / RESULTS).exists():
        if not resume:
            raise ConfigError(f'{out}: holds a campaign already; --resume to complete it, '
                              'or --out for a new directory')
        for name, text in copies.items():
            p = out / name
            if not p.is_file() or p.read_text(encoding='utf-8') != text:
                raise ConfigError(f'{out}: {name} differs from this campaign\'s: resuming '
                                  'would mix two campaigns (use another --out)')
        return
    (out / 'params').mkdir(parents=True, exist_ok=True)
    for name, text in copies.items():
        (out / name).write_text(text, encoding='utf-8')


def make_client(scheduler: str | None, workers: int | None) -> Any:
    """A Dask client: of ``scheduler``, or of a new LocalCluster (``workers`` processes,
    one thread each; default one per core; dashboard on a free port)."""
    from distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler, timeout='30s')
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=':0', scheduler_port=0)
    return Client(cluster)


def run_campaign(campaign: Campaign, out: Path, client: Any, params: Mapping[str, str],
                 limit: int | None = None, stream: TextIO = sys.stderr) -> ResultsFile:
    """Run the campaign's runs not yet in ``out/results.csv`` on ``client``.

    :param limit: run at most this many of the missing indices (lowest first)
    :returns: the results file (closed)
    """
    from distributed import as_completed
    results = ResultsFile(out / RESULTS, result_columns(campaign))
    try:
        todo = [i for i in range(campaign.runs) if i not in results.done()]
        if limit is not None:
            todo = todo[:limit]
        settings = run_settings(campaign)
        progress = Progress(len(todo) + len(results.done()), len(results.done()), stream)
        progress.failures = sum(bool(r['failed']) for r in final_rows(results.rows))
        token = f'{os.getpid()}-{time.time_ns()}'
        futures = [client.submit(run_task, run_spec(campaign, i, check=False), settings,
                                 params, key=f'campaign-{campaign.name}-{i}-{token}',
                                 pure=False) for i in todo]
        for fut in as_completed(futures):
            try:
                row = fut.result()
            except Exception as err:  # noqa: BLE001 - e.g. KilledWorker: left for --resume
                stream.write(f'\ncampaign: a task failed on the cluster: {err}\n')
                continue
            results.append(row)
            progress.update(row)
            fut.release()
        if progress.tty:
            stream.write('\n')
    finally:
        results.close()
    return results


# ------------------------------------------------------------ factor values
def check_factor_params(campaign: Campaign, files: Sequence[Path]) -> None:
    """Every value a factor can take (each value of a grid or choice, both bounds of a
    uniform draw: :func:`~unicycle_scenario.campaign.level_specs`) given to the nodes of a
    run and checked against each node's parameter ranges as the nodes build them
    (:func:`unicycle_bringup.param_check.check_run_params`), before any run starts: a
    value out of range is refused once, not met as an error row by every run.

    :raises ConfigError: naming the campaign file, the factor, the value, the node, the
        parameter and its range
    """
    from unicycle_bringup.param_check import check_run_params
    from unicycle_scenario.graph import build_graph

    graph = build_graph(record=False)
    source = campaign.source_path or campaign.name
    with tempfile.TemporaryDirectory(prefix='unicycle-campaign-check-') as tmp:
        for i, value, spec in level_specs(campaign):
            f = campaign.factors[i]
            where = f'{source}: factors[{i}] ({f.name} = {value!r}, target {f.target})'
            try:
                scenario = scenario_of(spec, Path(tmp) / 'scenario.yaml')
                check_run_params(scenario, files, graph, source=where)
            except (ConfigError, ValueError) as err:
                text = str(err).removeprefix(where + ': ')
                j = _factor_named(campaign, text, i)
                g = campaign.factors[j]
                raise ConfigError(f'{source}: factors[{j}] ({g.name} = '
                                  f'{spec.factors[g.name]!r}, target {g.target}): '
                                  f'{text}') from None


def _factor_named(campaign: Campaign, message: str, default: int) -> int:
    """The factor whose node parameter ``message`` names (``node N: key ...``): the value
    refused may be another factor's, of the run the checked value was put in."""
    for j, f in enumerate(campaign.factors):
        parts = f.target.split('.')
        if parts[0] == 'parameters' and \
                f'node {parts[1]}: {".".join(parts[2:])} ' in message:
            return j
    return default


# ------------------------------------------------------------- graph re-runs
def graph_rerun(campaign: Campaign, row: Mapping[str, Any], out: Path, domain: int,
                files: Sequence[Path]) -> tuple[bool, str, Path]:
    """Run one campaign run again through the whole node graph, recorded, and compare the
    bag's outcome and metrics with the campaign's row (exactly).

    :returns: ``(same, message, run_dir)``
    """
    from unicycle_bag.bag_reader import load_run
    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.run_params import graph_node_params

    index = int(row['index'])
    spec = run_spec(campaign, index)
    run_dir = out / f'run_{index:05d}'
    run_dir.mkdir(parents=True, exist_ok=True)
    path = (run_dir / 'scenario.yaml').resolve()
    path.write_text(spec.scenario_text, encoding='utf-8')
    scenario = parse_scenario(spec.scenario_text, str(path), 'run', path)
    graph = build_graph(record=True)
    result = run_graph(files, run_dir, graph_node_params(scenario, run_dir, graph=graph,
                                                         files=files),
                       graph=graph, env={'ROS_DOMAIN_ID': str(domain)},
                       timeout=max(120.0, 30.0 * scenario.duration))
    if result.plant_exit not in (0, 1) or result.died or result.bag_dir is None:
        return False, f'run {index}: the graph did not complete ({result.message})', run_dir
    again = run_outcome(load_run(result.bag_dir), scenario, campaign.stop_on_spinup,
                        campaign.failure, campaign.criteria, spec.event_time)
    diff = [f'{k}: campaign {row[k]!r}, graph {v!r}' for k, v in again.items()
            if not (row[k] == v or (isinstance(v, float) and math.isnan(v)
                                    and isinstance(row[k], float) and math.isnan(row[k])))]
    if diff:
        return False, f'run {index}: the graph differs: ' + '; '.join(diff), run_dir
    return True, f'run {index}: graph = campaign ({again["outcome"]}), bag {result.bag_dir}', \
        run_dir


# ----------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='campaign', description=__doc__.split('\n\n')[0])
    ap.add_argument('campaign', help='name in config/campaigns or a path')
    ap.add_argument('--out', type=Path, default=None,
                    help='campaign directory (default runs/campaigns/<name>)')
    ap.add_argument('--scheduler', default=None, help='tcp://host:8786 of a running cluster')
    ap.add_argument('--workers', type=int, default=None,
                    help='LocalCluster worker processes (default: one per core)')
    ap.add_argument('--resume', action='store_true', help='complete an interrupted campaign')
    ap.add_argument('--limit', type=int, default=None, help='run at most this many runs now')
    ap.add_argument('--record-failures', action='store_true',
                    help='re-run each failure through the node graph, recorded')
    ap.add_argument('--graph-check', type=int, default=0, metavar='N',
                    help='re-run N sampled runs through the node graph and compare')
    ap.add_argument('--report-only', action='store_true', help='only (re)write the report')
    ap.add_argument('--no-plots', action='store_true')
    ap.add_argument('--write-docs', action='store_true',
                    help='also write the campaign\'s page, figures and rows in '
                         'docs/results/campaigns/ (unicycle_experiments.campaign_docs)')
    ap.add_argument('--domain-id', type=int, default=None,
                    help='ROS_DOMAIN_ID of graph re-runs (default $ROS_DOMAIN_ID, else 0)')
    args = ap.parse_args(argv)
    lock = None
    try:
        campaign = load_campaign(find_campaign(args.campaign))
        files = default_params_files()
        check_factor_params(campaign, files)
        params = _params_texts(files)
        out = args.out or Path('runs') / 'campaigns' / campaign.name
        domain, lock = _graph_domain(args)
        if not args.report_only:
            prepare_dir(campaign, out, params, args.resume)
        elif not (out / RESULTS).exists():
            raise ConfigError(f'{out}: no {RESULTS} to report on')
    except ConfigError as err:
        if lock is not None:
            lock.release()
        print(f'campaign: {err}', file=sys.stderr)
        return 2
    try:
        return _campaign(args, campaign, params, out, domain)
    finally:
        if lock is not None:
            lock.release()


def _graph_domain(args: argparse.Namespace) -> tuple[int, Any]:
    """The ROS domain of the graph re-runs (``--domain-id``, else ``$ROS_DOMAIN_ID``, else
    0), checked and -- when re-runs are asked for -- locked before any run starts, as the
    runner does: ``(domain, lock)`` (lock ``None``: no re-runs, or this process holds it).

    :raises ConfigError: for a domain out of range, or one another run holds
    """
    from unicycle_bringup.arguments import domain_id
    from unicycle_bringup.graph_runner import DomainBusy, hold_domain

    if args.domain_id is not None:
        domain = domain_id(args.domain_id, '--domain-id')
    else:
        domain = domain_id(os.environ.get('ROS_DOMAIN_ID', '').strip() or 0, '$ROS_DOMAIN_ID')
    if not (args.record_failures or args.graph_check):
        return domain, None
    try:
        return domain, hold_domain(domain)
    except DomainBusy as err:
        raise ConfigError(f'ROS_DOMAIN_ID of the graph re-runs: {err}') from None


def _campaign(args: argparse.Namespace, campaign: Campaign, params: Mapping[str, str],
              out: Path, domain: int) -> int:
    """The campaign's runs, graph re-runs and report once everything is checked."""
    status = 0
    if not args.report_only:
        print(f'campaign {campaign.name}: {campaign.runs} runs of {campaign.base_path.name}, '
              f'seed {campaign.seed}; results {out / RESULTS}', file=sys.stderr, flush=True)
        client = None
        try:
            client = make_client(args.scheduler, args.workers)
            print(f'campaign: {len(client.scheduler_info()["workers"])} workers '
                  f'({args.scheduler or "LocalCluster"})', file=sys.stderr, flush=True)
            run_campaign(campaign, out, client, params, args.limit)
        except KeyboardInterrupt:
            print(f'\ncampaign: interrupted; finished runs are in {out / RESULTS}; '
                  '--resume completes the rest', file=sys.stderr)
            return 130
        finally:
            if client is not None:
                cluster = getattr(client, 'cluster', None)
                client.close()
                if cluster is not None and not args.scheduler:
                    cluster.close()
    rows = final_rows(read_rows(out / RESULTS))
    errors = [r for r in read_rows(out / RESULTS) if r['outcome'] == 'error'
              and int(r['index']) not in {x['index'] for x in rows}]
    for r in errors[:5]:
        print(f'campaign: run {r["index"]}: {r["error"]}', file=sys.stderr)
    graph_files = [out / 'params' / n for n in PARAMS_FILES]
    checks: list[Mapping[str, Any]] = []
    if args.record_failures:
        checks += [r for r in rows if r['failed']]
    if args.graph_check:
        rng = np.random.default_rng(np.random.SeedSequence(campaign.seed, spawn_key=(2**32,)))
        pick = rng.choice(len(rows), size=min(args.graph_check, len(rows)), replace=False)
        checks += [rows[int(i)] for i in sorted(pick) if rows[int(i)] not in checks]
    for check in checks:
        sub = 'failures' if check['failed'] and args.record_failures else 'graph_check'
        same, msg, _ = graph_rerun(campaign, check, out / sub, domain, graph_files)
        print(f'campaign: {msg}', file=sys.stderr)
        status = status or (0 if same else 1)
    rep = write_report(campaign, rows, out, plots=not args.no_plots,
                       notes=compensator_notes(params))
    print((out / 'report.md').read_text(encoding='utf-8'))
    print(f'campaign: report page {campaign_page(out, campaign.name)}')
    if args.write_docs:
        if rep['runs_done'] < campaign.runs:
            print(f'campaign: --write-docs needs every run; {campaign.runs - rep["runs_done"]} '
                  'left', file=sys.stderr)
            return 3
        for path in write_docs(campaign, rows, params):
            print(f'campaign: wrote {path}', file=sys.stderr)
    if status == 0 and rep['runs_done'] < campaign.runs:
        print(f'campaign: {campaign.runs - rep["runs_done"]} runs left; --resume',
              file=sys.stderr)
        status = 3
    return status


def main_entry() -> None:
    """Console script ``campaign``."""
    sys.exit(main())


if __name__ == '__main__':
    sys.exit(main())


