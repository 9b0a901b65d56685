"""The bag tools on cut, damaged and foreign files: they read what is there and say so.

The bag is a real recording (``sim --bag``: the in-process graph, the recorder's file
layout); the damaged copies are made from it here -- cut at 50 %, missing only its last 20
bytes, without ``metadata.yaml``, one chunk corrupted in the middle -- and the results are
read back with the ``mcap`` library (an independent reader).  Files that are no bag (a
text file, only the MCAP magic, an MCAP file with no record) are refused by every tool
with status 2 and a message naming the file, never a traceback.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import Writer

from unicycle_analysis import cli as analyze_cli
from unicycle_bag import replay
from unicycle_bag.bag_reader import read_raw, read_run_metadata
from unicycle_bag.recover import recover_main
from unicycle_scenario.bag_format import RUN_METADATA_NAME
from unicycle_sim import redrive, rerun
from unicycle_sim import run as sim_run

SCENARIO = """
name: damaged
description: a speed step and a push, 6 s
duration: 6.0
seed: 11
initial: {wheel_speed: 3.0, heading_deg: 0.0, roll_deg: 0.5, pitch_deg: 0.0}
setpoints:
  - {t: 1.5, wheel_speed: 3.5}
disturbances:
  - {t: 3.0, kind: push, lateral_force: 40.0, height: 0.9, duration: 0.15}
criteria: {no_fall: true, settling_time: 1.0}
"""

@pytest.fixture(scope='module')
def bag(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp('damaged')
    scen = tmp / 'damaged.yaml'
    scen.write_text(SCENARIO, encoding='utf-8')
    out = tmp / 'bag'
    assert sim_run.main(['--scenario', str(scen), '--bag', str(out)]) == 0
    return out


def _mcap(bag: Path) -> Path:
    (file,) = bag.glob('*.mcap')
    return file


def _copy(bag: Path, dst: Path, data: bytes, metadata: bool = True) -> Path:
    dst.mkdir(parents=True)
    (dst / _mcap(bag).name).write_bytes(data)
    if metadata:
        shutil.copy(bag / 'metadata.yaml', dst / 'metadata.yaml')
    return dst


def _messages(data: bytes) -> list[Message]:
    """The messages of an MCAP file, by the mcap library (CRCs checked; to the first bad
    record)."""
    out = []
    try:
        for record in StreamReader(io.BytesIO(data), validate_crcs=True).records:
            if isinstance(record, Message):
                out.append(record)
    except Exception:  # noqa: BLE001 - a cut file ends in a parse error
        pass
    return out


def _chunks(data: bytes) -> list[tuple[int, Chunk]]:
    """``(offset, chunk)`` of every chunk of an intact MCAP file."""
    out = []
    stream = io.BytesIO(data)
    reader = StreamReader(stream, emit_chunks=True)
    offset = 8
    for record in reader.records:
        if isinstance(record, Chunk):
            out.append((offset, record))
        offset = stream.tell()
    return out


CUTS = {'cut50': lambda d: d[:len(d) // 2], 'last20': lambda d: d[:-20]}


@pytest.mark.parametrize('metadata', [True, False], ids=['metadata', 'no-metadata'])
@pytest.mark.parametrize('cut', list(CUTS))
def test_a_cut_bag_is_read_to_its_last_whole_record_and_says_so(bag, tmp_path, capsys, cut,
                                                               metadata):
    data = _mcap(bag).read_bytes()
    damaged = _copy(bag, tmp_path / cut, CUTS[cut](data), metadata)
    whole = _messages(CUTS[cut](data))           # what the mcap library reads of the cut
    raw = read_raw(damaged)
    assert not raw.complete and 'cut short' in raw.problems[0]
    assert len(raw.messages) == len(whole) > 0
    if cut == 'last20':
        assert len(whole) == len(_messages(data)), 'only the footer is lost'
    # the run record is found wherever it is, with or without metadata.yaml
    meta = read_run_metadata(damaged)
    assert any(k.startswith('file:') and k.endswith('damaged.yaml') for k in meta), meta.keys()

    assert analyze_cli.main([str(damaged), '--no-png']) == (1 if cut == 'cut50' else 0)
    out = capsys.readouterr().out
    assert 'Scenario      damaged' in out and '(none)' not in out, out
    assert 'cut short' in out and 'its last step read is at t = ' in out, out
    if cut == 'cut50':
        assert 'run ended early' in out

    assert redrive.main([str(damaged), '--node', 'lateral_controller',
                         '--out', str(tmp_path / 'rd')]) == 0
    assert 'bit-identical' in capsys.readouterr().out
    assert rerun.main([str(damaged), '--out', str(tmp_path / 'rr')]) == 0
    out = capsys.readouterr().out
    assert 'bit-identical' in out and 'note  the parent bag' in out, out


def _text(tmp: Path) -> Path:
    d = tmp / 'text'
    d.mkdir()
    (d / 'run_0.mcap').write_text('this is not a bag\n')
    return d


def _magic_only(tmp: Path) -> Path:
    d = tmp / 'magic'
    d.mkdir()
    (d / 'run_0.mcap').write_bytes(b'\x89MCAP0\r\n')
    return d


def _empty_mcap(tmp: Path) -> Path:
    d = tmp / 'empty'
    d.mkdir()
    with open(d / 'run_0.mcap', 'wb') as f:
        writer = Writer(f)
        writer.start(profile='ros2', library='test')
        writer.finish()
    return d


TOOLS = {
    'analyze': lambda b, tmp: analyze_cli.main([str(b), '--no-png']),
    'replay': lambda b, tmp: replay.main([str(b), '--rate', 'max', '--no-keys']),
    'redrive': lambda b, tmp: redrive.main([str(b), '--node', 'lateral_controller',
                                            '--out', str(tmp / 'rd')]),
    'rerun': lambda b, tmp: rerun.main([str(b), '--out', str(tmp / 'rr')]),
    'bag_recover': lambda b, tmp: recover_main([str(b)]),
}
NOT_BAGS = {'text': (_text, 'not an MCAP file'),
            'magic_only': (_magic_only, 'no record after the magic'),
            'empty_mcap': (_empty_mcap, 'no message')}


@pytest.mark.parametrize('tool', list(TOOLS))
@pytest.mark.parametrize('kind', list(NOT_BAGS))
def test_a_file_that_is_no_bag_is_refused_by_every_tool(tool, kind, tmp_path, capsys,
                                                        monkeypatch):
    # replay would publish on this domain if it let the file through
    monkeypatch.setenv('ROS_DOMAIN_ID',
                       str(100 + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))))
    make, reason = NOT_BAGS[kind]
    path = make(tmp_path)
    before = sorted(p.name for p in path.iterdir())
    assert TOOLS[tool](path, tmp_path) == 2
    err = capsys.readouterr().err
    assert str(path) in err and (reason in err or (kind == 'empty_mcap' and 'no topic' in err)), err
    assert 'Traceback' not in err
    assert sorted(p.name for p in path.iterdir()) == before, 'the file is left as it was'


def test_bag_recover_keeps_every_intact_chunk_after_a_corrupt_one(bag, tmp_path, capsys):
    data = _mcap(bag).read_bytes()
    chunks = _chunks(data)
    assert len(chunks) >= 6, 'a bag of several chunks'
    offset, bad = chunks[len(chunks) // 3]
    lost = sum(isinstance(r, Message) for r in breakup_chunk(bad))
    total = len(_messages(data))
    corrupt = bytearray(data)
    middle = offset + 9 + len(bad.data) // 2 + 40       # inside its compressed records
    corrupt[middle:middle + 64] = b'\xff' * 64
    damaged = _copy(bag, tmp_path / 'corrupt', bytes(corrupt))
    assert len(_messages(bytes(corrupt))) < total - lost, 'the mcap library stops there'

    assert recover_main([str(damaged), '--no-backup']) == 0
    assert 'a damaged Chunk at byte' in capsys.readouterr().out
    with open(_mcap(damaged), 'rb') as f:                 # the recovered bag, indexed
        got = list(make_reader(f).iter_messages())
    assert len(got) == total - lost > 0
    last = max(m.log_time for m in _messages(data))
    assert max(m.log_time for _, _, m in got) == last, 'the chunks after it are kept'
    assert read_run_metadata(damaged).keys() >= {k for k in read_run_metadata(bag)}
    assert RUN_METADATA_NAME == 'unicycle_run'
