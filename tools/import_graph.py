#!/usr/bin/env python3
"""The import graph of the workspace's Python packages, and the layering rules it must obey.

Reads every ``src/<pkg>/<pkg>/**/*.py`` (and ``src/<pkg>/launch/*.py``) with :mod:`ast` -- no
code is imported or run -- and collects every ``import`` and ``from ... import``, wherever it
stands (module level, inside functions, under ``if TYPE_CHECKING:``), with relative imports
resolved, plus ``importlib.import_module('literal')`` and ``__import__('literal')``.  Test
directories are not scanned.

Usage::

    python tools/import_graph.py              # package -> package edges (ours only)
    python tools/import_graph.py --modules    # module -> module edges (ours only)
    python tools/import_graph.py --external   # package -> third-party top-level modules
    python tools/import_graph.py --check      # apply the rules; exit 1 on any violation

The rules (docs/design.md, package rules):

``layer``
    a package imports only the packages of its layer (:data:`ALLOWED`), so the arrows point
    one way: unicycle_model none of ours; unicycle_scenario the model; unicycle_lockstep
    (the lockstep protocol without ROS) model and scenario; unicycle_ros (the rclpy glue)
    those and msgs; plant, control, friction, teleop model, scenario, lockstep, ros, msgs --
    not each other (so teleop never the plant), teleop also the view's dead reckoning
    (the hold mode steers by it); unicycle_viz (the robot view: URDF,
    frames, dead reckoning, markers) the same; unicycle_bag (recorder, writer, reader,
    replay) the same service layers and the view's message builder; analysis model,
    scenario, the bag reader and the view's shape and frames (the animation); bringup
    (launch, the graph runner and its CLIs) model, scenario, lockstep, bag, analysis;
    unicycle_sim (the in-process runner and re-run
    tools) the cores, bag, analysis, the view and the graph runner; experiments all of
    those but the bench; the bench anything -- and no package may import the bench (nor,
    but the bench, the experiments).
``core-ros``
    a core module (every module that is not a node module, in the packages of
    :data:`CORE_PACKAGES`) imports no ROS module: rclpy, launch, unicycle_msgs, unicycle_ros,
    any ``*_msgs``/``*_srvs``/``*_interfaces`` package ... (:func:`is_ros_module`).
``core-node``
    a core module imports no node module (of its own package or any other), except the
    ROS glue :data:`GLUE_USERS` names for its package (the in-process runner's bags are
    encoded by :mod:`unicycle_bag.step_messages`, imported only when a bag is written).
``unknown-package``
    a package without an entry in :data:`ALLOWED` (a new package: give it a layer here).

Node modules (:func:`is_node_module`): ``*_node.py``, ``*_nodes.py``, ``node.py``,
``time_master.py``, everything in unicycle_ros, bringup's launch files, the modules of
:data:`NAMED_NODE_MODULES` and of :data:`GLUE_MODULES` (ROS message encoding outside a
node).
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_BASE = frozenset({'unicycle_model', 'unicycle_scenario'})
#: what the nodes' packages build on: the pure protocol, the ROS glue, the messages
_SERVICE = _BASE | {'unicycle_lockstep', 'unicycle_ros', 'unicycle_msgs'}
_CORES = frozenset({'unicycle_plant', 'unicycle_control', 'unicycle_friction', 'unicycle_teleop'})
_SIM = _BASE | _CORES | {'unicycle_lockstep', 'unicycle_bag', 'unicycle_analysis',
                         'unicycle_bringup', 'unicycle_viz'}

#: For each of our packages, the packages of ours it may import (besides itself).
ALLOWED: dict[str, frozenset[str]] = {
    'unicycle_msgs': frozenset(),
    'unicycle_model': frozenset(),
    'unicycle_scenario': frozenset({'unicycle_model'}),
    'unicycle_lockstep': _BASE,
    'unicycle_ros': _BASE | {'unicycle_lockstep', 'unicycle_msgs'},
    'unicycle_plant': _SERVICE,
    'unicycle_control': _SERVICE,
    'unicycle_friction': _SERVICE,
    'unicycle_teleop': _SERVICE | {'unicycle_viz'},   # the hold mode's dead reckoning
    'unicycle_viz': _SERVICE,
    'unicycle_bag': _SERVICE | {'unicycle_viz'},
    'unicycle_analysis': _BASE | {'unicycle_bag', 'unicycle_viz'},
    'unicycle_bringup': _BASE | {'unicycle_lockstep', 'unicycle_bag', 'unicycle_analysis'},
    'unicycle_sim': _SIM,
    'unicycle_experiments': _SIM | {'unicycle_sim'},
    'unicycle_bench': _SIM | _SERVICE | {'unicycle_sim', 'unicycle_experiments'},
}

#: Packages whose non-node modules are cores (no ROS, no node modules).
CORE_PACKAGES = frozenset({
    'unicycle_model', 'unicycle_scenario', 'unicycle_lockstep', 'unicycle_plant',
    'unicycle_control', 'unicycle_friction', 'unicycle_teleop', 'unicycle_bag',
    'unicycle_analysis', 'unicycle_bringup', 'unicycle_sim', 'unicycle_experiments',
    'unicycle_viz',
})

#: Packages whose every module is a node module (ROS glue).
NODE_PACKAGES = frozenset({'unicycle_ros'})

#: ROS glue outside a node: modules that build and serialize ROS messages.
GLUE_MODULES = frozenset({'unicycle_bag.step_messages', 'unicycle_viz.view_messages'})
#: Node modules not named ``*_node.py``: the ``replay`` command's node.
NAMED_NODE_MODULES = frozenset({'unicycle_bag.replay'})
#: The glue modules a core of each package may import (a core still imports no ROS itself).
GLUE_USERS: dict[str, frozenset[str]] = {'unicycle_sim': GLUE_MODULES}

#: Top-level modules that belong to ROS (besides ``*_msgs``, ``*_srvs``, ``*_interfaces``).
ROS_MODULES = frozenset({
    'rclpy', 'rcl', 'rmw', 'launch', 'launch_ros', 'launch_testing', 'launch_testing_ros',
    'rosidl_runtime_py', 'rosidl_parser', 'rosidl_pycommon', 'rosbag2_py', 'ros2cli',
    'message_filters', 'tf2_ros', 'rpyutils', 'unicycle_msgs', 'unicycle_ros',
})
_ROS_SUFFIXES = ('_msgs', '_srvs', '_interfaces')

_NODE_BASENAMES = frozenset({'node.py', 'time_master.py'})


@dataclass(frozen=True)
class Module:
    """One scanned source file.

    :param name: dotted module name (``unicycle_plant.plant_node``; a launch file is
        ``<pkg>.launch.<stem>``)
    :param package: our package it belongs to
    :param path: the file
    :param is_package: an ``__init__.py``
    """

    name: str
    package: str
    path: Path
    is_package: bool = False


@dataclass(frozen=True)
class Import:
    """One imported name: ``source`` imports ``target`` at ``path:line``.

    :param target: the dotted module imported; for ``from a import b`` it is ``a.b`` when
        that is one of our modules, else ``a``
    """

    source: Module
    target: str
    line: int

    @property
    def top(self) -> str:
        """The top-level package imported."""
        return self.target.split('.')[0]


@dataclass(frozen=True)
class Violation:
    """One broken rule, printed as ``file:line: [rule] message``."""

    path: Path
    line: int
    rule: str
    message: str

    def format(self, root: Path = ROOT) -> str:
        """The one-line form, with the path relative to ``root`` when it lies below it."""
        try:
            shown = self.path.relative_to(root)
        except ValueError:
            shown = self.path
        return f'{shown}:{self.line}: [{self.rule}] {self.message}'


def discover(root: Path = ROOT) -> list[Module]:
    """Every module of our packages under ``root/src`` (tests excluded), sorted by name."""
    modules: list[Module] = []
    for pkg_dir in sorted((root / 'src').glob('*/*/__init__.py')):
        pkg_dir = pkg_dir.parent
        package = pkg_dir.name
        if pkg_dir.parent.name != package:
            continue
        for path in sorted(pkg_dir.rglob('*.py')):
            rel = path.relative_to(pkg_dir.parent).with_suffix('')
            parts = list(rel.parts)
            is_package = parts[-1] == '__init__'
            if is_package:
                parts = parts[:-1]
            modules.append(Module('.'.join(parts), package, path, is_package))
        for path in sorted((pkg_dir.parent / 'launch').glob('*.py')):
            stem = path.name.split('.')[0]
            modules.append(Module(f'{package}.launch.{stem}', package, path))
    return sorted(modules, key=lambda m: m.name)


def is_node_module(module: Module) -> bool:
    """A node module (ROS glue) rather than a core; see the module docstring."""
    if module.package in NODE_PACKAGES or module.name in GLUE_MODULES | NAMED_NODE_MODULES:
        return True
    if '.launch.' in module.name:
        return True
    base = module.path.name
    return base in _NODE_BASENAMES or base.endswith(('_node.py', '_nodes.py'))


def is_core(module: Module) -> bool:
    """A pure core: a non-node module of a package in :data:`CORE_PACKAGES`."""
    return module.package in CORE_PACKAGES and not is_node_module(module)


def is_ros_module(name: str) -> bool:
    """Whether the dotted module ``name`` belongs to ROS (or to our ROS glue)."""
    top = name.split('.')[0]
    return top in ROS_MODULES or top.endswith(_ROS_SUFFIXES)


def _resolve_relative(module: Module, level: int, name: str | None) -> str:
    base = module.name.split('.')
    if not module.is_package:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return '.'.join(base + ([name] if name else []))


def _literal_import_call(node: ast.Call) -> str | None:
    func = node.func
    called = (func.attr if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name)
              and func.value.id == 'importlib' else func.id if isinstance(func, ast.Name) else None)
    if called not in ('import_module', '__import__') or not node.args:
        return None
    arg = node.args[0]
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str) \
            and not arg.value.startswith('.'):
        return arg.value
    return None


def imports_of(module: Module, known: Iterable[str] = ()) -> Iterator[Import]:
    """Every import in ``module``'s file.

    :param known: dotted names of our modules, to tell ``from pkg import submodule`` from
        ``from pkg import attribute``
    """
    known_set = set(known)
    tree = ast.parse(module.path.read_text(encoding='utf-8'), filename=str(module.path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield Import(module, alias.name, node.lineno)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _resolve_relative(module, node.level, node.module)
            else:
                base = node.module or ''
            for alias in node.names:
                sub = f'{base}.{alias.name}'
                yield Import(module, sub if sub in known_set else base, node.lineno)
        elif isinstance(node, ast.Call):
            literal = _literal_import_call(node)
            if literal:
                yield Import(module, literal, node.lineno)


def scan(root: Path = ROOT) -> tuple[list[Module], list[Import]]:
    """All modules under ``root/src`` and all their imports (in file and line order)."""
    modules = discover(root)
    known = {m.name for m in modules}
    found: list[Import] = []
    for module in modules:
        found.extend(sorted(set(imports_of(module, known)), key=lambda i: (i.line, i.target)))
    return modules, found


def _ours(modules: Sequence[Module]) -> set[str]:
    return {m.package for m in modules} | set(ALLOWED)


def check(modules: Sequence[Module], found: Iterable[Import]) -> list[Violation]:
    """The rule violations among ``found`` (see the module docstring for the rules)."""
    ours = _ours(modules)
    by_name = {m.name: m for m in modules}
    violations: list[Violation] = []
    unknown_reported: set[str] = set()
    for imp in found:
        src = imp.source
        if src.package not in ALLOWED:
            if src.package not in unknown_reported:
                unknown_reported.add(src.package)
                violations.append(Violation(
                    src.path, 1, 'unknown-package',
                    f'package {src.package} has no layer (add it to ALLOWED in '
                    f'tools/import_graph.py)'))
            continue
        allowed = ALLOWED[src.package]
        if imp.top in ours and imp.top != src.package and imp.top not in allowed:
            may = ', '.join(sorted(allowed)) or 'none of ours'
            violations.append(Violation(
                src.path, imp.line, 'layer',
                f'{src.package} imports {imp.target} (upward or sideways; {src.package} may '
                f'import: {may})'))
        if is_core(src):
            if is_ros_module(imp.target):
                violations.append(Violation(
                    src.path, imp.line, 'core-ros',
                    f'core module {src.name} imports {imp.target} (cores never import ROS; '
                    f'move it to a node module)'))
            target = by_name.get(imp.target)
            if target is not None and is_node_module(target) and not is_ros_module(imp.target) \
                    and imp.target not in GLUE_USERS.get(src.package, ()):
                violations.append(Violation(
                    src.path, imp.line, 'core-node',
                    f'core module {src.name} imports node module {imp.target}'))
    return violations


def package_edges(modules: Sequence[Module], found: Iterable[Import]) -> list[tuple[str, str]]:
    """Sorted distinct (importer, imported) pairs between our packages."""
    ours = _ours(modules)
    return sorted({(i.source.package, i.top) for i in found
                   if i.top in ours and i.top != i.source.package})


def module_edges(modules: Sequence[Module], found: Iterable[Import]) -> list[tuple[str, str]]:
    """Sorted distinct (importer, imported) pairs between our modules."""
    ours = _ours(modules)
    return sorted({(i.source.name, i.target) for i in found
                   if i.top in ours and i.target != i.source.name})


def external_edges(modules: Sequence[Module], found: Iterable[Import]) -> list[tuple[str, str]]:
    """Sorted distinct (our package, third-party or stdlib top-level module) pairs."""
    ours = _ours(modules)
    return sorted({(i.source.package, i.top) for i in found if i.top and i.top not in ours})


def main(argv: Sequence[str] | None = None) -> int:
    """Command line; see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--root', type=Path, default=ROOT,
                        help='workspace root (default: %(default)s)')
    what = parser.add_mutually_exclusive_group()
    what.add_argument('--modules', action='store_true',
                      help='module edges instead of package edges')
    what.add_argument('--external', action='store_true', help='edges to modules that are not ours')
    what.add_argument('--check', action='store_true', help='apply the rules; exit 1 on violations')
    args = parser.parse_args(argv)
    root = args.root.resolve()
    modules, found = scan(root)
    if args.check:
        violations = check(modules, found)
        for v in violations:
            print(v.format(root))
        print(f'import_graph: {len(violations)} violation(s) in {len(modules)} modules',
              file=sys.stderr)
        return 1 if violations else 0
    if args.modules:
        edges = module_edges(modules, found)
    elif args.external:
        edges = external_edges(modules, found)
    else:
        edges = package_edges(modules, found)
    for a, b in edges:
        print(f'{a} -> {b}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
