"""The committed generated module is exactly what the generator produces now."""

from __future__ import annotations

from unicycle_model import threebody_derive
from unicycle_model.threebody_derive import GENERATED_PATH, generate


def test_generated_module_is_up_to_date():
    """Regenerate (Kane derivation + code generation, ~5-10 s) and compare byte by byte."""
    fresh = generate()
    committed = GENERATED_PATH.read_text()
    assert fresh == committed, ('threebody_generated.py is stale: run '
                                '`python -m unicycle_model.threebody_derive`')


def test_check_mode_reports_a_difference(tmp_path, monkeypatch):
    """``--check`` exits 1 on a differing file and 0 on an identical one (no rewrite)."""
    text = GENERATED_PATH.read_text()
    monkeypatch.setattr(threebody_derive, 'generate', lambda: text)
    stale = tmp_path / 'gen.py'
    stale.write_text(text + '# edited\n')
    assert threebody_derive.main(['--check', '--output', str(stale)]) == 1
    assert stale.read_text().endswith('# edited\n')
    same = tmp_path / 'same.py'
    same.write_text(text)
    assert threebody_derive.main(['--check', '--output', str(same)]) == 0
