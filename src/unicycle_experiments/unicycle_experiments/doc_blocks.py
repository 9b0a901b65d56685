"""Generated blocks of the documentation: text a command writes and a check re-derives.

Every number a results page or README documents sits in a *generated block*, delimited by
two HTML comments that Markdown renders as nothing::

    <!-- generated: unicycle_experiments.friction_eval:comparison · friction_table --seeds 20 -->
    ...the text the command wrote...
    <!-- end generated: unicycle_experiments.friction_eval:comparison -->

* the block id is ``<module>:<name>``: the module that writes the block (and knows how to
  check it), and the block's name within that module;
* after ``·`` comes the command a reader runs to regenerate the block (free text, for people);
* the text between the two comments belongs to the command: it is replaced whole when the
  command writes it again, and nothing else of the page is touched.

:func:`blocks` finds the blocks of a page, :func:`replace_block` gives the page with one block's
text replaced (or raises if the block is missing or malformed), :func:`write_block` does that
to a file, :func:`repo_root` finds the repository whose pages they are.  Pure text
functions: no ROS, no numerics.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

__all__ = ['Block', 'BlockError', 'blocks', 'find_block', 'replace_block', 'write_block',
           'begin_marker', 'end_marker', 'line_differences', 'repo_root']

_ID = r'[A-Za-z_][\w.]*:[\w.-]+'
_BEGIN = re.compile(r'^<!-- generated: (?P<id>' + _ID + r')(?: · (?P<command>.*?))? -->$',
                    re.MULTILINE)
_END = re.compile(r'^<!-- end generated: (?P<id>' + _ID + r') -->$', re.MULTILINE)


class BlockError(ValueError):
    """A generated block is missing, unterminated, nested or duplicated."""


@dataclass(frozen=True)
class Block:
    """One generated block of a page.

    :param block_id: ``<module>:<name>``
    :param command: the regenerating command named in the opening marker ('' if none)
    :param body: the text between the markers (without the markers' own lines)
    :param start: offset of the body's first character in the page
    :param end: offset one past the body's last character (the end marker's line starts here)
    """

    block_id: str
    command: str
    body: str
    start: int
    end: int

    @property
    def module(self) -> str:
        """The module that writes and checks the block."""
        return self.block_id.split(':', 1)[0]

    @property
    def name(self) -> str:
        """The block's name within its module."""
        return self.block_id.split(':', 1)[1]


def begin_marker(block_id: str, command: str = '') -> str:
    """The opening comment of block ``block_id`` (one line, no newline)."""
    if not re.fullmatch(_ID, block_id):
        raise BlockError(f'block id {block_id!r} is not <module>:<name>')
    return f'<!-- generated: {block_id}' + (f' · {command}' if command else '') + ' -->'


def end_marker(block_id: str) -> str:
    """The closing comment of block ``block_id`` (one line, no newline)."""
    return f'<!-- end generated: {block_id} -->'


def blocks(text: str, source: str = '<text>') -> list[Block]:
    """The generated blocks of ``text``, in order.

    :param source: the page's name, for the error messages
    :raises BlockError: an opening marker without its end marker (or the reverse), a block
        inside another, or two blocks with one id
    """
    out: list[Block] = []
    ends = {m.start(): m for m in _END.finditer(text)}
    pos = 0
    seen: set[str] = set()
    for m in _BEGIN.finditer(text):
        if m.start() < pos:
            raise BlockError(f'{source}: block {m["id"]} opens inside block {out[-1].block_id}')
        body_start = m.end() + 1 if text[m.end():m.end() + 1] == '\n' else m.end()
        close = next((e for s, e in sorted(ends.items()) if s >= body_start), None)
        if close is None or close['id'] != m['id']:
            raise BlockError(f'{source}: block {m["id"]} has no end marker '
                             f'{end_marker(m["id"])!r} before the next block')
        if m['id'] in seen:
            raise BlockError(f'{source}: block {m["id"]} appears twice')
        seen.add(m['id'])
        del ends[close.start()]
        out.append(Block(m['id'], m['command'] or '', text[body_start:close.start()],
                         body_start, close.start()))
        pos = close.end()
    if ends:
        stray = next(iter(ends.values()))
        raise BlockError(f'{source}: end marker of {stray["id"]} without its opening marker')
    return out


def find_block(text: str, block_id: str, source: str = '<text>') -> Block:
    """The block ``block_id`` of ``text``.

    :raises BlockError: it is not there (or the page's blocks are malformed)
    """
    for b in blocks(text, source):
        if b.block_id == block_id:
            return b
    raise BlockError(f'{source}: no generated block {block_id!r} (add the markers '
                     f'{begin_marker(block_id)!r} … {end_marker(block_id)!r} where it belongs)')


def replace_block(text: str, block_id: str, body: str, source: str = '<text>') -> str:
    """``text`` with the body of block ``block_id`` replaced by ``body``.

    ``body`` gets a final newline if it has none, so the end marker stays on its own line.
    """
    b = find_block(text, block_id, source)
    if body and not body.endswith('\n'):
        body += '\n'
    return text[:b.start] + body + text[b.end:]


def write_block(path: Path, block_id: str, body: str) -> bool:
    """Replace block ``block_id`` of the page at ``path``; True if the page changed."""
    old = path.read_text(encoding='utf-8')
    new = replace_block(old, block_id, body, str(path))
    if new != old:
        path.write_text(new, encoding='utf-8')
    return new != old


def repo_root(start: Path | None = None) -> Path:
    """The repository whose pages the blocks are in: the nearest directory at or above
    ``start`` (default: the current directory), else above this source file, that holds
    ``README.md``, ``docs/`` and ``config/``.

    :raises FileNotFoundError: when there is none
    """
    here = Path(__file__).resolve().parent
    for origin in ((start or Path.cwd()).resolve(), here):
        for d in (origin, *origin.parents):
            if (d / 'README.md').is_file() and (d / 'docs').is_dir() and (d / 'config').is_dir():
                return d
    raise FileNotFoundError(f'no repository (README.md, docs/, config/) at or above '
                            f'{start or Path.cwd()} or {here}')


def line_differences(documented: str, derived: str, command: str = '') -> list[str]:
    """The lines where a block's documented text and the text derived from the code differ,
    each naming its line, both texts and the regenerating ``command`` (``[]``: equal).
    Leading and trailing blank lines of ``documented`` do not count."""
    doc = documented.strip('\n').splitlines()
    new = derived.strip('\n').splitlines()
    tail = f' (regenerate: {command})' if command else ''
    out = []
    for i in range(max(len(doc), len(new))):
        a = doc[i] if i < len(doc) else '<missing>'
        b = new[i] if i < len(new) else '<missing>'
        if a != b:
            out.append(f'line {i + 1}: documented {a!r}, derived {b!r}{tail}')
    return out
