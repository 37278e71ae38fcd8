"""
``fc-monitor`` loads only what the command it runs needs.

Every command starts by building the parser of all of them, so a heavy import at the
top of one command's module (matplotlib, scipy.optimize: half a second to a second each)
slowed every other command, and every test that runs one, by that much. The commands
that draw import the plots when they draw; the mode tracking imports scipy.optimize when
two modes' best matches collide.
"""

from pathlib import Path

import pytest

PAPER = str(Path(__file__).resolve().parents[2] / 'config' / 'omae2011_barge.yaml')
#: modules that only drawing (matplotlib), mode tracking (scipy.optimize) or the optional
#: extras (verify: mujoco; hydro: capytaine; fleet: dask; view: foxglove) need
HEAVY = ('matplotlib', 'scipy.optimize', 'mujoco', 'capytaine', 'dask', 'foxglove')
#: ``fc-monitor ARGS`` as the entry point runs it, then the heavy modules it loaded
RUN_AND_SAY_LOADED = (
    'import atexit, sys\n'
    f'heavy = {HEAVY!r}\n'
    "atexit.register(lambda: sys.stderr.write('loaded: ' + ' '.join(\n"
    '    m for m in heavy if m in sys.modules) + "\\n"))\n'
    'from fc_monitor.cli.main import main\n'
    'sys.exit(main())\n')


@pytest.mark.timeout(60)
@pytest.mark.parametrize('args', [
    ['--help'],
    ['modes', '--config', PAPER],
    ['assess', '--config', PAPER, '--hs', '1', '--tp', '9'],
    ['response', '--hs', '1', '--tp', '9', '--heading', '0', '--json'],
], ids=lambda args: args[0])
def test_a_command_that_does_not_draw_loads_no_plotting_or_optimizer(fc_monitor, args):
    out = fc_monitor(*args, python_prefix=RUN_AND_SAY_LOADED)
    assert out.returncode == 0, out.stderr
    loaded = [line for line in out.stderr.splitlines() if line.startswith('loaded:')]
    assert loaded == ['loaded: '], out.stderr


@pytest.mark.timeout(60)
def test_a_command_imports_no_other_commands_module(fc_monitor):
    """``fc-monitor modes`` builds its own parser: the other commands are names only."""
    from fc_monitor.cli.main import COMMANDS
    others = [f'fc_monitor.cli.{name}' for name in COMMANDS if name != 'modes']
    probe = (
        'import atexit, sys\n'
        f'others = {others!r}\n'
        "atexit.register(lambda: sys.stderr.write('commands: ' + ' '.join(\n"
        '    m for m in others if m in sys.modules) + "\\n"))\n'
        'from fc_monitor.cli.main import main\n'
        'sys.exit(main())\n')
    out = fc_monitor('modes', '--config', PAPER, python_prefix=probe)
    assert out.returncode == 0, out.stderr
    assert [line for line in out.stderr.splitlines() if line.startswith('commands:')] == [
        'commands: '], out.stderr
    # and every command is still there, by name and with its help, for --help
    listed = fc_monitor('--help')
    assert listed.returncode == 0
    for name in COMMANDS:
        assert f'    {name} ' in listed.stdout, name
