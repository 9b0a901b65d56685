"""Generator of ``_threebody_rk4.h``: the nonlinear model's RK4 step and its constrained
accelerations in C (issue 13).

The nonlinear plant integrates with the ``rk4`` closure of
:mod:`unicycle_model.threebody_generated` (plain-float code generated from the sympy Kane
derivation) and takes its hold torques from the ``constrained`` closure.  This module
translates each function's syntax tree, statement by statement, into a C function
(``threebody_rk4``, ``threebody_constrained``): every arithmetic operation is emitted fully
parenthesized in the tree's own order, so the compiled code (``_kernels.c``, built without
FMA contraction or a sincos rewrite) rounds exactly as CPython does and gives bit-identical
results (``test/test_kernels.py``).  Division by zero and an infinite ``sin``/``cos``
argument set an error code that the extension raises as CPython would
(``ZeroDivisionError``, ``ValueError: math domain error``).

Only the constructs those generated functions use are accepted (float assignments, tuple
assignments, ``-=``/``+=``, ``if`` on the flags and on ``start is None``, conditional
expressions, ``+ - * /``, unary minus, ``sin``/``cos``, float constants); anything else
stops the generation with the line it met.

``PYTHONPATH=src/unicycle_plant python -m unicycle_plant.kernels_codegen [--write | --check]``
rewrites (or checks) the committed header in the source tree (without ``PYTHONPATH``: the
installed copy); the test suite checks that the installed copy is up to date.
"""

from __future__ import annotations

import ast
import inspect
import sys
from pathlib import Path
from typing import NoReturn

from unicycle_model import threebody_generated
from unicycle_model.codegen import generator_main

__all__ = ['HEADER_PATH', 'generate', 'main']

HEADER_PATH = Path(__file__).with_name('_threebody_rk4.h')
_FLAGS = ('free0', 'free23', 'free4')
_OPS = {ast.Add: '+', ast.Sub: '-', ast.Mult: '*'}


class _Translator:
    def __init__(self, fn: ast.FunctionDef, constants: int) -> None:
        self.fn = fn
        self.params = [a.arg for a in fn.args.args]
        self.constants = constants
        self.locals: list[str] = []
        self.lines: list[str] = []
        self.tmp = 0

    def fail(self, node: ast.AST, what: str) -> NoReturn:
        raise ValueError(f'threebody_generated.{self.fn.name} line '
                         f'{getattr(node, "lineno", "?")}: '
                         f'{what} is not translated')

    def local(self, name: str) -> str:
        if name not in self.params and name not in self.locals and not self._is_k(name):
            self.locals.append(name)
        return name

    def _is_k(self, name: str) -> bool:
        return name.startswith('k') and name[1:].isdigit()

    # ---- expressions
    def expr(self, node: ast.expr) -> str:
        if isinstance(node, ast.BinOp):
            left, right = self.expr(node.left), self.expr(node.right)
            if isinstance(node.op, ast.Div):
                return f'pdiv({left}, {right}, &err)'
            op = _OPS.get(type(node.op))
            if op is None:
                self.fail(node, f'operator {type(node.op).__name__}')
            return f'({left} {op} {right})'
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return f'(-{self.expr(node.operand)})'
        if isinstance(node, ast.Name):
            if node.id in _FLAGS:
                self.fail(node, f'flag {node.id} as a value')
            if self._is_k(node.id) and int(node.id[1:]) >= self.constants:
                self.fail(node, f'constant {node.id}')
            return node.id
        if isinstance(node, ast.Constant) and isinstance(node.value, float):
            return repr(node.value)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                and node.func.id in ('sin', 'cos') and len(node.args) == 1 and not node.keywords:
            return f'p{node.func.id}({self.expr(node.args[0])}, &err)'
        if isinstance(node, ast.IfExp):
            return f'({self.cond(node.test)} ? {self.expr(node.body)} : {self.expr(node.orelse)})'
        self.fail(node, f'expression {ast.unparse(node)!r}')

    def cond(self, node: ast.expr) -> str:
        if isinstance(node, ast.Name) and node.id in _FLAGS:
            return node.id
        if (isinstance(node, ast.Compare) and isinstance(node.left, ast.Name)
                and node.left.id == 'start' and len(node.ops) == 1
                and isinstance(node.ops[0], ast.Is) and isinstance(node.comparators[0],
                                                                   ast.Constant)
                and node.comparators[0].value is None):
            return '(start == NULL)'
        self.fail(node, f'condition {ast.unparse(node)!r}')

    # ---- statements
    def emit(self, text: str, depth: int) -> None:
        self.lines.append('    ' * depth + text)

    def block(self, body: list[ast.stmt], depth: int) -> None:
        for st in body:
            self.stmt(st, depth)

    def stmt(self, st: ast.stmt, depth: int) -> None:
        if isinstance(st, ast.Expr) and isinstance(st.value, ast.Constant):
            return                                     # the docstring
        if isinstance(st, ast.Assign):
            value = st.value
            for target in st.targets:
                if isinstance(target, ast.Name):
                    if len(st.targets) > 1 and not isinstance(value, ast.Constant):
                        self.fail(st, 'a chained assignment of an expression')
                    self.emit(f'{self.local(target.id)} = {self.expr(value)};', depth)
                elif isinstance(target, ast.Tuple) and isinstance(value, ast.Tuple) \
                        and len(target.elts) == len(value.elts):
                    # all right-hand sides first, as Python evaluates them
                    names = []
                    for elt, val in zip(target.elts, value.elts):
                        if not isinstance(elt, ast.Name):
                            self.fail(st, 'a nested target')
                        tmp = f'tmp_{self.tmp}'
                        self.tmp += 1
                        self.local(tmp)
                        self.emit(f'{tmp} = {self.expr(val)};', depth)
                        names.append((elt.id, tmp))
                    for name, tmp in names:
                        self.emit(f'{self.local(name)} = {tmp};', depth)
                elif isinstance(target, ast.Tuple) and isinstance(value, ast.Name) \
                        and value.id == 'start':
                    for i, elt in enumerate(target.elts):
                        if not isinstance(elt, ast.Name):
                            self.fail(st, 'a nested target')
                        self.emit(f'{self.local(elt.id)} = start[{i}];', depth)
                else:
                    self.fail(st, 'this assignment')
            return
        if isinstance(st, ast.AugAssign) and isinstance(st.target, ast.Name) \
                and type(st.op) in _OPS:
            name = st.target.id
            self.emit(f'{self.local(name)} = ({name} {_OPS[type(st.op)]} '
                      f'{self.expr(st.value)});', depth)
            return
        if isinstance(st, ast.If):
            self.emit(f'if ({self.cond(st.test)}) {{', depth)
            self.block(st.body, depth + 1)
            if st.orelse:
                self.emit('} else {', depth)
                self.block(st.orelse, depth + 1)
            self.emit('}', depth)
            return
        if isinstance(st, ast.Return) and isinstance(st.value, ast.Tuple):
            for i, elt in enumerate(st.value.elts):
                self.emit(f'out[{i}] = {self.expr(elt)};', depth)
            self.emit('return err;', depth)
            return
        self.fail(st, f'statement {type(st).__name__}')

    def function(self) -> str:
        self.block(self.fn.body, 1)
        tail = [*_FLAGS, 'start'] if self.params[-1:] == ['start'] else [*_FLAGS]
        doubles = [p for p in self.params if p not in tail]
        if self.params[-len(tail):] != tail or len(doubles) != len(self.params) - len(tail):
            raise ValueError(f'{self.fn.name} parameters changed: {self.params}')
        sig = ', '.join([*(f'double {p}' for p in doubles), *(f'int {f}' for f in _FLAGS),
                         *(['const double *start'] if 'start' in tail else []),
                         'const double *k', 'double *out'])
        head = [f'static int threebody_{self.fn.name}({sig})', '{', '    int err = 0;']
        head += [f'    const double k{i} = k[{i}];' for i in range(self.constants)]
        head += [f'    double {name} = 0.0;' for name in self.locals]
        return '\n'.join([*head, *self.lines, '}'])


def _def(name: str) -> ast.FunctionDef:
    tree = ast.parse(inspect.getsource(threebody_generated))
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return node
    raise ValueError(f'threebody_generated has no {name}')


def generate() -> str:
    """The text of ``_threebody_rk4.h``."""
    n = threebody_generated.N_CONSTANTS
    rk4, constrained = _def('rk4'), _def('constrained')
    bodies = [_Translator(fn, n).function() for fn in (rk4, constrained)]
    rk4_params = ', '.join(a.arg for a in rk4.args.args)
    constrained_params = ', '.join(a.arg for a in constrained.args.args)
    return f'''/* GENERATED by unicycle_plant.kernels_codegen from
 * unicycle_model/threebody_generated.py (bind(k) -> rk4, constrained): do not edit;
 * regenerate with `PYTHONPATH=src/unicycle_plant python -m unicycle_plant.kernels_codegen`.
 * Included by _kernels.c.
 *
 * threebody_rk4({rk4_params}, k[{n}], out[12]);
 * threebody_constrained({constrained_params}, k[{n}], out[7]):
 * the same operations in the same order as the Python functions; start == NULL: none
 * given.  Return 0, or KERNEL_ZERO_DIVISION / KERNEL_DOMAIN (what CPython would raise).
 */
{bodies[0]}

{bodies[1]}
'''


def main(argv: list[str] | None = None) -> int:
    """``--write`` (default) or ``--check`` the committed header."""
    return generator_main(generate, HEADER_PATH, (__doc__ or '').splitlines()[0], argv)


if __name__ == '__main__':
    sys.exit(main())
