"""The ROS package: its metadata, and a real ``colcon build`` of it."""

import ast
import json
import os
from pathlib import Path
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

REPO = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
SKIP = {'.git', '.venv', 'build', 'install', 'log', 'test', '.pytest_cache', '__pycache__'}


def test_package_xml_is_format_3_ament_python():
    root = ET.parse(REPO / 'package.xml').getroot()
    assert root.tag == 'package' and root.get('format') == '3'
    assert root.findtext('name') == 'fc_monitor'
    assert root.find('export').findtext('build_type') == 'ament_python'
    depends = {e.text for e in root.findall('depend')}
    assert {'rclpy', 'std_msgs', 'sensor_msgs', 'diagnostic_msgs'} <= depends
    test_depends = {e.text for e in root.findall('test_depend')}
    assert {'ament_flake8', 'ament_pep257', 'python3-pytest'} <= test_depends


#: every package fc_monitor imports at run time: (its rosdep key in package.xml, its PyPI name
#: in setup.py's install_requires); None where it has none (the ROS packages are not on PyPI
#: under their names, three Python packages have no rosdep key: package.xml says why)
RUN_TIME_IMPORTS = {
    'rclpy': ('rclpy', None),
    'rcl_interfaces': ('rcl_interfaces', None),
    'builtin_interfaces': ('builtin_interfaces', None),
    'std_msgs': ('std_msgs', None),
    'sensor_msgs': ('sensor_msgs', None),
    'diagnostic_msgs': ('diagnostic_msgs', None),
    'ament_index_python': ('ament_index_python', None),
    'numpy': ('python3-numpy', 'numpy'),
    'scipy': ('python3-scipy', 'scipy'),
    'yaml': ('python3-yaml', 'PyYAML'),
    'matplotlib': ('python3-matplotlib', 'matplotlib'),
    'PIL': ('python3-pil', 'Pillow'),
    'mcap_ros2': ('mcap-ros2-support', 'mcap-ros2-support'),
    'mcap': (None, 'mcap'),
    'zstandard': (None, 'zstandard'),
    'lz4': (None, 'lz4'),
}
#: imported only by the commands of setup.py's optional extras, by extra
OPTIONAL_IMPORTS = {'capytaine': 'hydro', 'xarray': 'hydro', 'mujoco': 'verify',
                    'dask': 'fleet', 'distributed': 'fleet', 'foxglove': 'view',
                    'wavespectra': 'spectra'}
#: ... and their PyPI names where the import's is another
OPTIONAL_PYPI = {'foxglove': 'foxglove-sdk'}


def _imports():
    """Return {top-level package: files} of every absolute import in fc_monitor/."""
    found = {}
    for path in sorted((REPO / 'fc_monitor').rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split('.')[0]
                if top != 'fc_monitor' and top not in sys.stdlib_module_names:
                    found.setdefault(top, set()).add(str(path.relative_to(REPO)))
    return found


def _setup_keyword(name):
    """Return the literal value of a keyword of the setup() call in setup.py."""
    tree = ast.parse((REPO / 'setup.py').read_text(encoding='utf-8'))
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, 'id', None) == 'setup')
    return ast.literal_eval(next(k.value for k in call.keywords if k.arg == name))


def test_every_run_time_import_is_declared_for_rosdep_and_pip():
    imports = _imports()
    undeclared = {name: sorted(files) for name, files in imports.items()
                  if name not in RUN_TIME_IMPORTS and name not in OPTIONAL_IMPORTS}
    assert not undeclared, (
        f'fc_monitor imports {undeclared}, declared nowhere: add its rosdep key to '
        'package.xml, its PyPI name to setup.py install_requires (unpinned) and '
        'requirements.txt (pinned), and both to RUN_TIME_IMPORTS here; or, for an optional '
        'command, an extra of setup.py and OPTIONAL_IMPORTS')
    assert set(RUN_TIME_IMPORTS) <= set(imports), 'declared but no longer imported: ' + \
        ', '.join(sorted(set(RUN_TIME_IMPORTS) - set(imports)))
    root = ET.parse(REPO / 'package.xml').getroot()
    keys = {e.text for tag in ('depend', 'exec_depend') for e in root.findall(tag)}
    comments = re.findall(r'<!--(.*?)-->', (REPO / 'package.xml').read_text(encoding='utf-8'),
                          re.S)
    requires = _setup_keyword('install_requires')
    pins = {line.split('==')[0].split('[')[0].lower()
            for line in (REPO / 'requirements.txt').read_text(encoding='utf-8').splitlines()
            if '==' in line and not line.startswith('#')}
    for name, (key, pypi) in RUN_TIME_IMPORTS.items():
        if key is not None:
            assert key in keys, f'package.xml does not name {key} (for import {name})'
        else:                 # no rosdep key: a comment of package.xml says how it comes
            assert any('no rosdep key' in c and re.search(rf'(?<![\w-]){name}(?![\w-])', c)
                       for c in comments), f'package.xml does not say why {name} has no rosdep key'
        if pypi is not None:
            assert pypi in requires, f'setup.py install_requires lacks {pypi} (import {name})'
            assert pypi.lower() in pins, f'requirements.txt does not pin {pypi}'
    # unpinned, and nothing beyond the run-time imports (setuptools: the build's own)
    assert all(not re.search(r'[=<>!~;\[]', r) for r in requires), requires
    declared = {p for _, p in RUN_TIME_IMPORTS.values() if p is not None} | {'setuptools'}
    assert set(requires) == declared
    extras = _setup_keyword('extras_require')
    for name, extra in OPTIONAL_IMPORTS.items():
        pypi = OPTIONAL_PYPI.get(name, name)
        assert any(r.split('==')[0] == pypi for r in extras[extra]), (name, extra)
        assert not any(name in r for r in requires) and name not in keys


def test_setup_cfg_puts_scripts_where_ros2_run_looks():
    text = (REPO / 'setup.cfg').read_text(encoding='utf-8')
    assert 'script_dir=$base/lib/fc_monitor' in text
    assert 'install_scripts=$base/lib/fc_monitor' in text
    assert (REPO / 'resource' / 'fc_monitor').is_file()


@pytest.mark.slow
@pytest.mark.colcon
@pytest.mark.timeout(300)
def test_colcon_build_installs_a_working_package(tmp_path):
    colcon = shutil.which('colcon', path=str(BIN))
    assert colcon, 'colcon is installed by `make venv` (requirements.txt)'
    src = tmp_path / 'src' / 'fc_monitor'

    def ignore(folder, names):
        return [n for n in names if n in SKIP or n.endswith('.egg-info')]

    shutil.copytree(REPO, src, ignore=ignore)
    env = {**os.environ, 'PATH': f'{BIN}{os.pathsep}{os.environ.get("PATH", "")}'}
    build = subprocess.run([colcon, 'build', '--base-paths', 'src'], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=240)
    assert build.returncode == 0, build.stdout + build.stderr
    install = tmp_path / 'install' / 'fc_monitor'
    script = install / 'lib' / 'fc_monitor' / 'fc-monitor'
    assert script.is_file()
    assert (install / 'share' / 'fc_monitor' / 'package.xml').is_file()
    assert (install / 'share' / 'fc_monitor' / 'config' / 'omae2011_barge.yaml').is_file()
    assert (install / 'share' / 'fc_monitor' / 'config' / 'omae2011_consistent.yaml').is_file()
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'fc_monitor').is_file()
    # the installed command runs from the install space, not from this checkout
    run = subprocess.run(['bash', '-c', f'. install/setup.sh && cd / && {script} modes --json'],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    assert doc['model_file'].startswith(str(install / 'share'))
    assert len(doc['modes']) == 7
