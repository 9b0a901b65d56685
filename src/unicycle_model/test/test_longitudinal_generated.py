"""The committed longitudinal module is what the generator produces, and equals sympy."""

from __future__ import annotations

import numpy as np
import pytest

from unicycle_model import longitudinal, longitudinal_derive, longitudinal_generated
from unicycle_model.longitudinal_derive import GENERATED_PATH, PARAMETERS, generate


@pytest.fixture(scope='module')
def derived():
    """The symbolic matrices (Lagrange derivation, ~1-3 s) and their lambdify function."""
    matrices = longitudinal_derive.derive()
    return matrices, longitudinal_derive.lambdified(matrices)


def test_generated_module_is_up_to_date():
    """Regenerate in memory and compare byte by byte with the committed file."""
    fresh = generate()
    committed = GENERATED_PATH.read_text()
    assert fresh == committed, ('longitudinal_generated.py is stale: run '
                                '`python -m unicycle_model.longitudinal_derive --write`')


def test_check_mode_reports_a_difference(tmp_path, monkeypatch):
    """``--check`` exits 1 on a differing file and 0 on an identical one (no rewrite)."""
    text = GENERATED_PATH.read_text()
    monkeypatch.setattr(longitudinal_derive, 'generate', lambda: text)
    stale = tmp_path / 'gen.py'
    stale.write_text(text + '# edited\n')
    assert longitudinal_derive.main(['--check', '--output', str(stale)]) == 1
    assert stale.read_text().endswith('# edited\n')
    same = tmp_path / 'same.py'
    same.write_text(text)
    assert longitudinal_derive.main(['--check', '--output', str(same)]) == 0
    written = tmp_path / 'written.py'
    assert longitudinal_derive.main(['--write', '--output', str(written)]) == 0
    assert written.read_text() == text


def test_parameters_match():
    assert longitudinal_generated.PARAMETERS == PARAMETERS


def _random_points(n: int, seed: int = 7) -> np.ndarray:
    """Physically plausible parameter points (all positive, wide ranges)."""
    rng = np.random.default_rng(seed)
    lo = np.array([0.5, 0.05, 1e-4, 1.0, 0.05, 0.1, 0.0, 0.0, 1.0, 1.0])
    hi = np.array([20.0, 0.5, 0.5, 50.0, 1.5, 30.0, 5.0, 2.0, 200.0, 20.0])
    return lo + (hi - lo) * rng.random((n, len(PARAMETERS)))


def test_generated_equals_sympy_bitwise(derived):
    """At random points the generated floats equal lambdify's exactly (``==``, not close)."""
    _, fn = derived
    for point in _random_points(200):
        values = [float(v) for v in point]
        gen = longitudinal_generated.matrices(*values)
        ref = [np.array(v, dtype=float) for v in fn(*values)]
        for name, a, b in zip(longitudinal_derive.MATRICES, gen, ref):
            assert a.dtype == np.float64 and a.shape == b.shape, name
            assert np.array_equal(a, b), (name, values, a, b)


def test_generated_equals_symbolic_substitution(derived):
    """Independently of any printer: exact rational substitution agrees to rounding."""
    matrices, _ = derived
    symbols = [longitudinal_derive.sp.Symbol(p) for p in PARAMETERS]
    for point in _random_points(10, seed=11):
        subs = dict(zip(symbols, (longitudinal_derive.sp.Rational(float(v)) for v in point)))
        gen = longitudinal_generated.matrices(*(float(v) for v in point))
        for a, mat in zip(gen, matrices):
            exact = np.array(mat.subs(subs).evalf(30).tolist(), dtype=float)
            np.testing.assert_allclose(a, exact, rtol=1e-13, atol=1e-13)


def test_robot_model_uses_generated_code_bitwise(robot, derived):
    """``longitudinal_model(robot)`` equals the former run-time lambdify path exactly."""
    _, fn = derived
    m_b, l_b, i_b = longitudinal.body_properties(robot)
    dr = robot.drive
    values = (robot.wheel.mass, robot.wheel.radius, robot.wheel.spin_inertia, m_b, l_b, i_b,
              dr.pitch_gear_ratio ** 2 * dr.pitch_rotor_inertia, dr.wheel_joint_damping,
              dr.pitch_gear_ratio, robot.gravity)
    ref = [np.array(v, dtype=float) for v in fn(*values)]
    model = longitudinal.longitudinal_model(robot)
    for a, b in zip((model.mass, model.damping, model.stiffness, model.input), ref):
        assert np.array_equal(a, b.reshape(a.shape))


def test_generated_module_does_not_import_sympy():
    """Run-time modules: no sympy import in the generated code or in longitudinal.py."""
    import ast
    from pathlib import Path
    for mod in (longitudinal_generated, longitudinal):
        tree = ast.parse(Path(mod.__file__).read_text())
        names = {alias.name.split('.')[0] for node in ast.walk(tree)
                 if isinstance(node, (ast.Import, ast.ImportFrom))
                 for alias in node.names}
        names |= {node.module.split('.')[0] for node in ast.walk(tree)
                  if isinstance(node, ast.ImportFrom) and node.module}
        assert 'sympy' not in names, mod.__name__


def test_building_the_model_loads_no_sympy():
    """A fresh interpreter builds the robot's model without importing sympy."""
    import subprocess
    import sys
    from pathlib import Path
    robot_yaml = Path(__file__).resolve().parents[3] / 'config' / 'robot.yaml'
    code = ('import sys\n'
            'from unicycle_model.config import load_robot_params\n'
            'from unicycle_model.longitudinal import longitudinal_model\n'
            f'longitudinal_model(load_robot_params([{str(robot_yaml)!r}])).state_space()\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] == "sympy"))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == '[]'
