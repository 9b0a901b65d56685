"""The ``design`` command: table rows, figures, bad input; the benchmark helper runs."""

from __future__ import annotations

from unicycle_control.benchmark import bench_lateral_laws
from unicycle_control.design_cli import main
from unicycle_control.params import LATERAL_LAWS

FIGURES = ('fig2_3_4_7_open_loop_root_locus.png', 'fig2_6_thesis_schedule_root_locus.png',
           'fig4_8_lqr_schedule.png', 'fig4_10_z_gains.png', 'fig4_9_nyquist_gain_margin.png',
           'fig4_11_nyquist_rate_sector.png', 'fig4_12_nyquist_rate_sector_fast.png')


def test_design_command_writes_table_and_figures(tmp_path, capsys):
    assert main(['--out', str(tmp_path)]) == 0
    text = capsys.readouterr().out
    for key in ('eq 4.105 K0', 'fig 4.9 max|g(jw)|', 'eq 4.120 lower bound', 'eq 4.140 H[2,1]',
                'eq 4.142 eigenvalue', 'mirrored', 'eq 2.5'):
        assert key in text, key
    for name in FIGURES:
        f = tmp_path / name
        assert f.is_file() and f.stat().st_size > 5000, name
        assert f.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_design_command_bad_file(tmp_path, capsys):
    bad = tmp_path / 'control.yaml'
    bad.write_text('/**/lateral_controller:\n  ros__parameters:\n    lateral:\n      law: nope\n')
    assert main(['--control', str(bad), '--no-figures']) == 2
    assert 'control.yaml' in capsys.readouterr().err


def test_bench_lateral_laws_runs():
    res = bench_lateral_laws(steps=20)
    assert [r[0] for r in res] == list(LATERAL_LAWS)
    assert all(r[1] > 0 and r[2] >= r[1] for r in res)


def test_design_floquet_writes_table_and_figure(tmp_path, capsys):
    assert main(['floquet', '--out', str(tmp_path), '--amplitudes', '0.5,3',
                 '--frequencies', '0.1,1.0']) == 0
    text = capsys.readouterr().out
    lines = [ln for ln in text.splitlines() if ln.startswith('| ')]
    assert lines[0].startswith('| A [rad/s]') and len(lines) == 3
    assert lines[1].startswith('| 0.5 | **')          # below the floor's reach: unstable
    assert lines[2].startswith('| 3 | 0.')            # stable at 0.1 Hz ...
    assert lines[2].rstrip(' |').endswith('**')       # ... not at 1 Hz
    png = tmp_path / 'floquet_stability_map.png'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_design_floquet_bad_input(capsys):
    assert main(['floquet', '--amplitudes', '9', '--no-figures']) == 2
    assert '[0, 5.7]' in capsys.readouterr().err
    assert main(['floquet', '--law', 'lti_lqg', '--no-figures']) == 2
    assert 'observer' in capsys.readouterr().err
