"""The command line of the generators of committed code (``*_derive.py`` → ``*_generated.py``).

``python -m unicycle_model.<name>_derive [--write | --check] [--output FILE]``: write the
generated module (the default), or compare the file with a fresh generation and exit 1 when
it differs (the regeneration tests do the same in-process).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

__all__ = ['generator_main']


def generator_main(generate: Callable[[], str], default_output: Path, description: str,
                   argv: list[str] | None = None) -> int:
    """Run a generator's command line.

    :param generate: returns the generated module's text
    :param default_output: the committed module
    :param description: one line for ``--help``
    :param argv: arguments (default: ``sys.argv[1:]``)
    :returns: 0, or 1 when ``--check`` finds a difference
    """
    parser = argparse.ArgumentParser(description=description)
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument('--write', action='store_true', help='rewrite the module (default)')
    mode.add_argument('--check', action='store_true', help='compare, do not write')
    parser.add_argument('--output', type=Path, default=default_output)
    ns = parser.parse_args(sys.argv[1:] if argv is None else argv)
    text = generate()
    if ns.check:
        same = ns.output.exists() and ns.output.read_text() == text
        print(f'{ns.output}: {"up to date" if same else "DIFFERS from a fresh generation"}')
        return 0 if same else 1
    ns.output.write_text(text)
    print(f'wrote {ns.output}')
    return 0
