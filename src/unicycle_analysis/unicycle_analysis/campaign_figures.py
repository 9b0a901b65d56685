"""Campaign figures: the recovery envelope and the failure rate per factor level.

* :func:`envelope_figure`: one panel per level of the envelope's panel factor (e.g. the
  push height); in a panel one square per cell of its x and y factors (e.g. wheel speed x
  push force), coloured by the share of runs that pass the campaign's criteria, labelled
  with passes of runs and the 95 % Clopper-Pearson interval of the pass rate; a black
  step line at the first y level with a failure in each column (the recovered / fallen
  boundary); the thesis's range of a factor, where it names one, shaded.
* :func:`failure_rate_figure`: the failure rate per level of each varied factor with its
  interval.

Both return the matplotlib figure (Agg backend); :func:`save_figures` writes the PNGs.
No ROS dependency.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from unicycle_scenario.campaign import TARGET_UNITS, Campaign, Factor

from .campaign_report import (
    OUTCOME_LABELS,
    Cell,
    cell_table,
    envelope_factors,
    factor_levels,
    failure_table,
    is_numeric,
    pass_text,
)

__all__ = ['envelope_figure', 'failure_rate_figure', 'save_figures']


def _pyplot() -> Any:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _level_labels(f: Factor, rows: Sequence[Mapping[str, Any]]) -> list[str]:
    return [label for label, _, _ in factor_levels(f, [r[f.name] for r in rows])]


def _axis_position(f: Factor, rows: Sequence[Mapping[str, Any]], value: float) -> float:
    """Where ``value`` of factor ``f`` falls on its categorical axis (level i at i)."""
    centres = [float(v) for _, v, _ in factor_levels(f, [r[f.name] for r in rows])]
    return float(np.interp(value, centres, np.arange(len(centres)),
                           left=-0.5, right=len(centres) - 0.5))


def envelope_figure(campaign: Campaign, rows: Sequence[Mapping[str, Any]]) -> Any:
    """The recovery envelope of documented rows (module docstring); ``None`` when the
    campaign has fewer than two varied factors."""
    ef = envelope_factors(campaign)
    if ef is None:
        return None
    fx, fy, fp = ef
    plt = _pyplot()
    xl, yl = _level_labels(fx, rows), _level_labels(fy, rows)
    panels = _level_labels(fp, rows) if fp else ['']
    cmap = plt.get_cmap('RdYlGn')
    width = max(3.2, 0.9 * len(xl) + 1.6)
    height = max(3.2, 0.42 * len(yl) + 1.6)
    fig, axes = plt.subplots(1, len(panels), figsize=(width * len(panels) + 1.0, height),
                             squeeze=False, sharey=True)
    names = ([fp.name] if fp else []) + [fx.name, fy.name]
    cells = cell_table(campaign, rows, names)
    fail = ' or '.join(OUTCOME_LABELS[o] for o in campaign.failure)
    for ax, panel in zip(axes[0], panels):
        mine: list[Cell] = [c for c in cells if not fp or c.key[0] == panel]
        first_fail = {i: len(yl) for i in range(len(xl))}
        for c in mine:
            i, j = xl.index(c.key[-2]), yl.index(c.key[-1])
            share = c.passed / c.runs
            ax.add_patch(plt.Rectangle((i - 0.46, j - 0.46), 0.92, 0.92,
                                       color=cmap(share), lw=0))
            text = f'{c.passed}/{c.runs}\n{100 * c.low:.0f}–{100 * c.high:.0f} %'
            ax.text(i, j, text, ha='center', va='center', fontsize=6,
                    color='black' if 0.25 < share < 0.85 else 'white' if share <= 0.25
                    else 'black')
            if c.failures:
                first_fail[i] = min(first_fail[i], j)
        if is_numeric(fy):        # the boundary along an ordered y axis
            xs, ys = [], []
            for i in range(len(xl)):
                xs += [i - 0.5, i + 0.5]
                ys += [first_fail[i] - 0.5] * 2
            ax.plot(xs, ys, color='black', lw=2.0, label=f'first {fy.name} with a {fail}')
        thesis = campaign.thesis
        band = thesis.band if thesis else None
        if thesis is not None and band is not None and band[0] in (fy.name, fx.name):
            f = fy if band[0] == fy.name else fx
            lo, hi = (_axis_position(f, rows, v) for v in band[1:])
            span = ax.axhspan if f is fy else ax.axvspan
            span(lo, hi, color='tab:blue', alpha=0.18, lw=0,
                 label=f'thesis: {band[1]:g}–{band[2]:g} {TARGET_UNITS.get(f.target, "")} '
                       f'({thesis.source})')
        ax.set_xlim(-0.5, len(xl) - 0.5)
        ax.set_ylim(-0.5, len(yl) - 0.5)
        ax.set_xticks(range(len(xl)), xl, fontsize=7,
                      rotation=30 if fx.sampling == 'uniform' else 0)
        ax.set_yticks(range(len(yl)), yl, fontsize=7)
        ax.set_xlabel(f'{fx.label} ({fx.target})', fontsize=8)
        if fp:
            ax.set_title(f'{fp.label} = {panel}', fontsize=9)
    axes[0][0].set_ylabel(f'{fy.label} ({fy.target})', fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, fontsize=7, loc='upper center', ncol=len(labels),
                   bbox_to_anchor=(0.5, 0.0), frameon=False)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 100))
    fig.colorbar(sm, ax=list(axes[0]), fraction=0.04, pad=0.02,
                 label='runs that pass [%]')
    fig.suptitle(f'{campaign.name}: pass = {pass_text(campaign)}', fontsize=8)
    return fig


def failure_rate_figure(campaign: Campaign, rows: Sequence[Mapping[str, Any]]) -> Any:
    """Failure rate [%] per level of each varied factor, with its 95 % interval."""
    plt = _pyplot()
    varied = [f for f in campaign.factors if f.sampling != 'value']
    table = failure_table(campaign, rows)
    fig, axes = plt.subplots(1, len(varied), figsize=(3.6 * len(varied), 3.2), squeeze=False)
    for ax, f in zip(axes[0], varied):
        levels = table[f.name]
        x = np.arange(len(levels))
        rate = np.array([lv.rate for lv in levels]) * 100
        err = np.array([[lv.rate - lv.low, lv.high - lv.rate] for lv in levels]).T * 100
        ax.errorbar(x, rate, yerr=err, fmt='o', capsize=3)
        ax.set_xticks(x, [lv.label for lv in levels], rotation=30, ha='right', fontsize=7)
        ax.set_ylabel('failure rate [%] (95 % interval)', fontsize=8)
        ax.set_title(f.label, fontsize=9)
        ax.set_ylim(-2, 102)
    fig.suptitle(f'{campaign.name}: failure = '
                 f'{" or ".join(OUTCOME_LABELS[o] for o in campaign.failure)}', fontsize=10)
    fig.tight_layout()
    return fig


def save_figures(campaign: Campaign, rows: Sequence[Mapping[str, Any]], out_dir: Path,
                 prefix: str = '') -> dict[str, str]:
    """Write ``<prefix>envelope.png`` and ``<prefix>failure_rate.png`` (PNG metadata
    without a software version or date, so the files depend on the rows alone).

    :returns: figure kind -> file name
    """
    plt = _pyplot()
    out: dict[str, str] = {}
    meta = {'Software': None}
    figs = {'envelope': envelope_figure(campaign, rows)}
    if any(f.sampling != 'value' for f in campaign.factors):
        figs['failure_rate'] = failure_rate_figure(campaign, rows)
    for kind, fig in figs.items():
        if fig is None:
            continue
        name = f'{prefix}{kind}.png'
        fig.savefig(out_dir / name, dpi=110, metadata=meta, bbox_inches='tight')
        plt.close(fig)
        out[kind] = name
    return out
