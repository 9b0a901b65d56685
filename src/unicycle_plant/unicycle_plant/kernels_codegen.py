"""Generator of ``_threebody.c``: the nonlinear model's RK4 step and its constrained
accelerations as a C extension module, ``unicycle_plant._threebody``.

The nonlinear plant integrates with the ``rk4`` closure of
:mod:`unicycle_model.threebody_generated` (plain-float code generated from the sympy Kane
derivation) and takes its hold torques from the ``constrained`` closure.  This module
translates each function's syntax tree, statement by statement, into a C function: every
arithmetic operation is emitted fully parenthesized in the tree's own order, so the
compiled code (built without FMA contraction or a sincos rewrite, ``setup.py``) rounds
exactly as CPython does and gives bit-identical results (``test/test_kernels.py``).
Division by zero and an infinite ``sin``/``cos`` argument raise what CPython raises
(``ZeroDivisionError``, ``ValueError: math domain error``).  Each function is wrapped for
Python with the closure's own parameters after the constants ``k``:
``rk4(k, h, psi, ..., start)``, ``constrained(k, sphi, ...)``.

Only the constructs those generated functions use are accepted (float assignments, tuple
assignments, ``-=``/``+=``, ``if`` on the flags and on ``start is None``, conditional
expressions, ``+ - * /``, unary minus, ``sin``/``cos``, float constants); anything else
stops the generation with the line it met.

``PYTHONPATH=src/unicycle_plant python -m unicycle_plant.kernels_codegen [--write | --check]``
rewrites (or checks) the committed module in the source tree (without ``PYTHONPATH``: the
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

__all__ = ['SOURCE_PATH', 'generate', 'main']

SOURCE_PATH = Path(__file__).with_name('_threebody.c')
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

    def wrapper(self, outputs: int) -> str:
        """The Python entry point: ``k``, then the function's own parameters."""
        name = self.fn.name
        doubles = [p for p in self.params if p not in (*_FLAGS, 'start')]
        has_start = self.params[-1] == 'start'
        nargs = 1 + len(self.params)
        lines = ['static PyObject *',
                 f'{name}_py(PyObject *self, PyObject *const *args, Py_ssize_t nargs)', '{',
                 '    (void)self;',
                 f'    if (nargs != {nargs}) {{',
                 f'        PyErr_SetString(PyExc_TypeError, "{name} expects {nargs} '
                 f'arguments");',
                 '        return NULL;', '    }',
                 f'    double k[{self.constants}], v[{len(doubles)}], out[{outputs}];',
                 f'    if (get_doubles(args[0], k, {self.constants}, "constants"))',
                 '        return NULL;',
                 f'    for (int i = 0; i < {len(doubles)}; i++) {{',
                 '        v[i] = PyFloat_AsDouble(args[1 + i]);',
                 '        if (v[i] == -1.0 && PyErr_Occurred())',
                 '            return NULL;', '    }']
        flags = []
        for i, flag in enumerate(_FLAGS):
            lines.append(f'    int {flag} = PyObject_IsTrue(args[{1 + len(doubles) + i}]);')
            flags.append(flag)
        lines += [f'    if ({" || ".join(f"{f} < 0" for f in flags)})', '        return NULL;']
        call = [f'v[{i}]' for i in range(len(doubles))] + flags
        if has_start:
            lines += ['    double st[5];', '    const double *start = NULL;',
                      f'    if (args[{nargs - 1}] != Py_None) {{',
                      f'        if (get_doubles(args[{nargs - 1}], st, 5, "start"))',
                      '            return NULL;', '        start = st;', '    }']
            call.append('start')
        lines += [f'    int err = threebody_{name}({", ".join(call)}, k, out);',
                  '    if (err)', '        return kernel_error(err);',
                  f'    return float_tuple(out, {outputs});', '}']
        return '\n'.join(lines)


def _def(name: str) -> ast.FunctionDef:
    tree = ast.parse(inspect.getsource(threebody_generated))
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return node
    raise ValueError(f'threebody_generated has no {name}')


def _outputs(fn: ast.FunctionDef) -> int:
    returns = [st for st in ast.walk(fn) if isinstance(st, ast.Return)]
    sizes = {len(st.value.elts) for st in returns if isinstance(st.value, ast.Tuple)}
    if len(sizes) != 1 or len(returns) != len(
            [st for st in returns if isinstance(st.value, ast.Tuple)]):
        raise ValueError(f'{fn.name}: expected returns of one tuple size, got {sizes}')
    return sizes.pop()


def generate() -> str:
    """The text of ``_threebody.c``."""
    n = threebody_generated.N_CONSTANTS
    fns = _def('rk4'), _def('constrained')
    translators = [_Translator(fn, n) for fn in fns]
    bodies = [t.function() for t in translators]
    wrappers = [t.wrapper(_outputs(fn)) for t, fn in zip(translators, fns)]
    sigs = [f'{fn.name}(k[{n}], {", ".join(a.arg for a in fn.args.args)}) -> '
            f'{_outputs(fn)} floats' for fn in fns]
    return f'''/* GENERATED by unicycle_plant.kernels_codegen from
 * unicycle_model/threebody_generated.py (bind(k) -> rk4, constrained): do not edit;
 * regenerate with `PYTHONPATH=src/unicycle_plant python -m unicycle_plant.kernels_codegen`.
 *
 * The extension module unicycle_plant._threebody:
 *   {sigs[0]}
 *   {sigs[1]}
 * the same operations in the same order as the Python closures (bound to k); start None:
 * none given.  Built without FMA contraction and without the sin/cos -> sincos rewrite
 * (setup.py), so every product and sum rounds as CPython's, and sin/cos are the libm
 * calls math.sin/math.cos make; division by zero and an infinite sin/cos argument raise
 * what CPython raises.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define KERNEL_ZERO_DIVISION 1
#define KERNEL_DOMAIN 2

static inline double
pdiv(double a, double b, int *err)
{{
    if (b == 0.0 && !*err)
        *err = KERNEL_ZERO_DIVISION;
    return a / b;
}}

static inline double
psin(double x, int *err)
{{
    if (isinf(x) && !*err)
        *err = KERNEL_DOMAIN;
    return sin(x);
}}

static inline double
pcos(double x, int *err)
{{
    if (isinf(x) && !*err)
        *err = KERNEL_DOMAIN;
    return cos(x);
}}

static PyObject *
kernel_error(int err)
{{
    if (err == KERNEL_ZERO_DIVISION)
        PyErr_SetString(PyExc_ZeroDivisionError, "float division by zero");
    else
        PyErr_SetString(PyExc_ValueError, "math domain error");
    return NULL;
}}

static int
get_doubles(PyObject *seq, double *out, Py_ssize_t n, const char *what)
{{
    if (!PyTuple_Check(seq) || PyTuple_GET_SIZE(seq) != n) {{
        PyErr_Format(PyExc_TypeError, "%s: expected a tuple of %zd floats", what, n);
        return -1;
    }}
    for (Py_ssize_t i = 0; i < n; i++) {{
        double v = PyFloat_AsDouble(PyTuple_GET_ITEM(seq, i));
        if (v == -1.0 && PyErr_Occurred())
            return -1;
        out[i] = v;
    }}
    return 0;
}}

static PyObject *
float_tuple(const double *v, int n)
{{
    PyObject *res = PyTuple_New(n);
    if (res == NULL)
        return NULL;
    for (int i = 0; i < n; i++) {{
        PyObject *f = PyFloat_FromDouble(v[i]);
        if (f == NULL) {{
            Py_DECREF(res);
            return NULL;
        }}
        PyTuple_SET_ITEM(res, i, f);
    }}
    return res;
}}

{bodies[0]}

{bodies[1]}

{wrappers[0]}

{wrappers[1]}

static PyMethodDef methods[] = {{
    {{"rk4", (PyCFunction)(void (*)(void))rk4_py, METH_FASTCALL,
     "{sigs[0]}: one RK4 step of the three-body model."}},
    {{"constrained", (PyCFunction)(void (*)(void))constrained_py, METH_FASTCALL,
     "{sigs[1]}: accelerations and hold torques of the locked contacts."}},
    {{NULL, NULL, 0, NULL}},
}};

static struct PyModuleDef module = {{
    PyModuleDef_HEAD_INIT, "_threebody",
    "The nonlinear three-body model's rk4 and constrained, generated from "
    "unicycle_model.threebody_generated.", -1, methods, NULL, NULL, NULL, NULL,
}};

PyMODINIT_FUNC
PyInit__threebody(void)
{{
    return PyModule_Create(&module);
}}
'''


def main(argv: list[str] | None = None) -> int:
    """``--write`` (default) or ``--check`` the committed module."""
    return generator_main(generate, SOURCE_PATH, (__doc__ or '').splitlines()[0], argv)


if __name__ == '__main__':
    sys.exit(main())
