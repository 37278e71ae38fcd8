"""The decision core is pure: no ROS, no log format, no clock, no printing."""

import ast
from pathlib import Path

import fc_monitor.assessment
import pytest

PACKAGE_DIR = Path(fc_monitor.assessment.__file__).parent
MODULES = sorted(PACKAGE_DIR.glob('*.py'))
ALLOWED_ROOTS = {'dataclasses', 'enum', 'math', 'typing', 'numpy', 'scipy', 'fc_monitor'}
FORBIDDEN_NAMES = {'print', '__import__', 'open', 'input', 'exec', 'eval'}


def _imported_roots(source: str) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            roots.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            roots.add('.' if node.level else node.module.split('.')[0])
    return roots


def _called_names(source: str) -> set[str]:
    return {node.func.id for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)}


def test_the_checker_sees_forbidden_imports_and_calls():
    source = ('import time\nfrom datetime import datetime\nimport rclpy.node\n'
              'from mcap.writer import Writer\nprint(__import__("os"))\n')
    assert {'time', 'datetime', 'rclpy', 'mcap'} <= _imported_roots(source)
    assert {'print', '__import__'} <= _called_names(source)


def test_every_module_of_the_core_is_checked():
    names = {module.name for module in MODULES}
    assert {'__init__.py', 'spectrum.py', 'metrics.py', 'alarm.py', 'decision.py',
            'resonance_advice.py'} <= names


@pytest.mark.parametrize('module', MODULES, ids=[module.name for module in MODULES])
def test_core_imports_only_numpy_scipy_and_the_standard_library(module):
    source = module.read_text(encoding='utf-8')
    roots = _imported_roots(source)
    assert roots <= ALLOWED_ROOTS, roots - ALLOWED_ROOTS
    assert not roots & {'rclpy', 'mcap', 'time', 'datetime'}


@pytest.mark.parametrize('module', MODULES, ids=[module.name for module in MODULES])
def test_core_prints_nothing_and_opens_nothing(module):
    called = _called_names(module.read_text(encoding='utf-8'))
    assert not called & FORBIDDEN_NAMES
