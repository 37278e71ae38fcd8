"""A signal whose KeyboardInterrupt Python swallows still ends the command as interrupted."""
import subprocess
import sys
import textwrap

import pytest

# SIGTERM arrives while Python runs a finaliser: the handler's KeyboardInterrupt is dropped
# there ("Exception ignored in ..."), as CI saw it dropped inside importlib's lock callback.
SCRIPT = textwrap.dedent("""
    import os, signal, sys
    from fc_monitor.cli import outputs

    class SignalWhenCollected:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGTERM)

    outputs.raise_keyboard_interrupt_on_sigterm()
    out = sys.argv[1]
    try:
        with outputs.new_output(out) as scratch:
            open(scratch, 'w').write('half')
            SignalWhenCollected()           # collected at once: the signal comes in __del__
            print('ran on', flush=True)     # the exception was swallowed: the block goes on
    except KeyboardInterrupt as err:
        print('interrupted', err, outputs.interruption_note())
        sys.exit(130)
    print('finished')
""")


@pytest.mark.timeout(60)
def test_a_signal_swallowed_in_a_finaliser_still_interrupts_and_writes_nothing(tmp_path):
    out = tmp_path / 'o.txt'
    done = subprocess.run([sys.executable, '-c', SCRIPT, str(out)], capture_output=True,
                          text=True, timeout=50)
    assert done.stdout.splitlines()[0] == 'ran on'      # the case: Python dropped it
    assert done.returncode == 130, done.stdout + done.stderr
    assert done.stdout.splitlines()[1] == (f'interrupted SIGTERM {out} was not written '
                                           '(nothing of it is left)')
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []               # nor its temporary folder
    assert 'Traceback' not in done.stderr and 'Exception ignored' not in done.stderr


HANDLED = textwrap.dedent("""
    import os, signal
    from fc_monitor.cli import outputs

    outputs.raise_keyboard_interrupt_on_sigterm()
    try:
        os.kill(os.getpid(), signal.SIGINT)
        signal.pause()
    except KeyboardInterrupt as err:
        print('handled', err, flush=True)   # a command's own stop (view ends so on Ctrl-C)
    outputs.raise_if_interrupted()
    print('finished')
""")


@pytest.mark.timeout(60)
def test_a_signal_the_command_handled_is_not_raised_again():
    done = subprocess.run([sys.executable, '-c', HANDLED], capture_output=True, text=True,
                          timeout=50)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.splitlines() == ['handled SIGINT', 'finished']
