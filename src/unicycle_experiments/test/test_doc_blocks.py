"""Generated blocks: found, replaced whole, and malformed pages refused by name."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_experiments.doc_blocks import (
    BlockError,
    begin_marker,
    blocks,
    end_marker,
    find_block,
    line_differences,
    replace_block,
    write_block,
)

PAGE = f"""# Page

Text before.

{begin_marker('pkg.mod:table', 'tool --seeds 20')}
| a | b |
|---|---|
| 1 | 2 |
{end_marker('pkg.mod:table')}

Between.

{begin_marker('pkg.other:figure')}
old figure text
{end_marker('pkg.other:figure')}
After.
"""


def test_blocks_are_found_with_module_name_and_command() -> None:
    found = blocks(PAGE)
    assert [b.block_id for b in found] == ['pkg.mod:table', 'pkg.other:figure']
    assert found[0].module == 'pkg.mod' and found[0].name == 'table'
    assert found[0].command == 'tool --seeds 20'
    assert found[1].command == ''
    assert found[0].body == '| a | b |\n|---|---|\n| 1 | 2 |\n'


def test_replace_touches_only_the_block() -> None:
    new = replace_block(PAGE, 'pkg.other:figure', 'new figure text')
    assert 'old figure text' not in new and 'new figure text\n' + end_marker(
        'pkg.other:figure') in new
    assert new.replace('new figure text', 'old figure text') == PAGE
    assert find_block(new, 'pkg.mod:table').body == find_block(PAGE, 'pkg.mod:table').body


def test_write_block_reports_a_change(tmp_path: Path) -> None:
    p = tmp_path / 'page.md'
    p.write_text(PAGE, encoding='utf-8')
    assert write_block(p, 'pkg.mod:table', 'x\n')
    assert not write_block(p, 'pkg.mod:table', 'x\n')
    assert find_block(p.read_text(encoding='utf-8'), 'pkg.mod:table').body == 'x\n'


@pytest.mark.parametrize('page, words', [
    (begin_marker('a.b:c') + '\nbody\n', 'no end marker'),
    ('body\n' + end_marker('a.b:c') + '\n', 'without its opening marker'),
    (begin_marker('a.b:c') + '\n' + begin_marker('a.b:d') + '\n' + end_marker('a.b:d')
     + '\n' + end_marker('a.b:c') + '\n', 'no end marker'),
    (2 * (begin_marker('a.b:c') + '\nx\n' + end_marker('a.b:c') + '\n'), 'twice'),
])
def test_malformed_pages_are_refused(page: str, words: str) -> None:
    with pytest.raises(BlockError, match=words):
        blocks(page, 'page.md')


def test_a_missing_block_names_the_markers_to_add() -> None:
    with pytest.raises(BlockError, match='no generated block .pkg.mod:absent.'):
        replace_block(PAGE, 'pkg.mod:absent', 'x')
    with pytest.raises(BlockError, match='not <module>:<name>'):
        begin_marker('nocolon')


def test_line_differences_name_the_line_both_texts_and_the_command() -> None:
    assert line_differences('\na\nb\n', 'a\nb') == []
    (diff,) = line_differences('a\nb\n', 'a\nc\n', 'tool --write-docs')
    assert diff == "line 2: documented 'b', derived 'c' (regenerate: tool --write-docs)"
    assert line_differences('a\n', 'a\nb\n') == ["line 2: documented '<missing>', derived 'b'"]
