"""
The conventions every command's outputs share, written once (like argparse's error hook).

- An output is never replaced without ``--force``; with it, a file, or a folder that
  holds a bag (``metadata.yaml`` and ``.mcap`` files) and nothing else, is replaced
  only once the new one is complete.
- Missing parent folders are created.
- An output is written under its own name inside a hidden temporary folder beside it
  (``.NAME.partial-PID/NAME``) and renamed into place at the end, so that an
  interruption (Ctrl-C, SIGTERM) or an error leaves either the complete output or none.
  :func:`interruption_note` says which, for the message of an interrupted command.
- A name given on the command line (a topic, a joint, a namespace) that matches nothing
  in the input is refused by :func:`require_match` in one sentence (exit 2), or said in
  one WARN line by :func:`warn` where an empty answer is legitimate.
- An output's format is chosen by its suffix, checked while the arguments are parsed
  (:func:`file_with_suffix`).
"""

import argparse
import contextlib
import os
from pathlib import Path
import shutil
import signal
import sys
from typing import Callable, Iterable, Iterator, List, Optional, Tuple, Union

from fc_monitor.errors import InputError, OutputError

#: exit code of a command ended by Ctrl-C or SIGTERM (128 + SIGINT, as shells report it)
EXIT_INTERRUPTED = 130

_PathLike = Union[str, 'os.PathLike[str]']

#: figure formats of ``--plot`` (``sweep``, ``limits``)
PLOT_SUFFIXES = ('.png', '.svg')

#: outputs completed by this process, and outputs abandoned (with whether one was there before)
_completed: List[Path] = []
_abandoned: List[Tuple[Path, bool]] = []
_signalled: List[str] = []               # signals whose KeyboardInterrupt Python swallowed


def _is_bag_folder(folder: Path) -> bool:
    """Return whether ``folder`` holds a bag and nothing else (what --force may replace)."""
    entries = list(folder.iterdir())
    return all(e.is_file() and (e.name == 'metadata.yaml' or e.suffix == '.mcap')
               for e in entries)


def file_with_suffix(suffixes: Tuple[str, ...], what: str) -> Callable[[str], str]:
    """
    Return an argparse ``type`` that accepts a file name ending in one of ``suffixes``.

    A name that does not is refused while the arguments are parsed, in one sentence
    naming the name, the suffixes and ``what`` they choose (e.g. 'the figure format').
    """
    def check(text: str) -> str:
        if Path(text).suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(
                f'{text!r} must end in {" or ".join(suffixes)} ({what})')
        return text
    return check


#: the argparse ``type`` of ``--plot``
plot_file = file_with_suffix(PLOT_SUFFIXES, 'the figure format')


def check_new_output(path: _PathLike, force: bool, option: str = '--out') -> Path:
    """
    Refuse ``path`` if it exists and ``force`` is not given; return it as a Path.

    An empty folder counts as free. With ``force`` a file, or a folder holding only a
    bag, may be replaced; any other folder is refused even then.

    Raises
    ------
    OutputError
        In one sentence naming the path and the option.

    """
    final = Path(path)
    if final.is_dir():
        if not any(final.iterdir()):
            return final
        if not force:
            raise OutputError(f'{option} {final}: the folder exists already and is not '
                              'empty; give a new name, or add --force to replace it')
        if not _is_bag_folder(final):
            raise OutputError(f'{option} {final}: the folder holds more than a bag '
                              '(metadata.yaml and .mcap files); --force replaces only a '
                              'file or a bag folder, give a new name')
    elif final.exists() and not force:
        raise OutputError(f'{option} {final}: the file exists already; give a new name, or '
                          'add --force to replace it')
    return final


@contextlib.contextmanager
def new_output(path: _PathLike, force: bool = False, option: str = '--out'
               ) -> Iterator[Path]:
    """
    Yield where to write the output ``path``; move it into place when the block ends.

    The yielded path has the same name as ``path`` (a file or a folder, as the caller
    writes it) inside a hidden temporary folder beside ``path``. If the block ends
    with an exception (Ctrl-C included), the temporary folder is removed and nothing
    is left at ``path`` but what was there before.

    Raises
    ------
    OutputError
        ``path`` exists and ``force`` is not given, or its folder cannot be created.

    """
    final = check_new_output(path, force, option)
    parent = final.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        scratch = parent / f'.{final.name}.partial-{os.getpid()}'
        if scratch.exists():
            shutil.rmtree(scratch)
        scratch.mkdir()
    except OSError as err:
        raise OutputError(f'{option} {final}: cannot write in the folder {parent}: '
                          f'{err.strerror or err}') from err
    existed = final.exists()
    try:
        yield scratch / final.name
        raise_if_interrupted()              # a signal whose exception was swallowed
        _move_into_place(scratch / final.name, final, option)
        if final.exists():
            _completed.append(final)
    except BaseException:
        _abandoned.append((final, existed))
        raise
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _move_into_place(written: Path, final: Path, option: str) -> None:
    """Rename the finished output to its name (replacing the old one, as --force allowed)."""
    if not written.exists():
        return                              # the command decided to write nothing
    try:
        if final.is_dir():
            old = written.parent / (final.name + '.old')
            final.rename(old)               # an empty folder, or a bag --force replaces
            written.rename(final)
        else:
            os.replace(written, final)
    except OSError as err:
        raise OutputError(f'{option} {final}: cannot move the finished output into place: '
                          f'{err.strerror or err}') from err


def interruption_note() -> str:
    """Say what an interrupted command leaves behind: which outputs are complete, which not."""
    parts = [f'{p} was not replaced (the one there before is left as it was)' if existed
             else f'{p} was not written (nothing of it is left)' for p, existed in _abandoned]
    parts += [f'{p} is complete' for p in _completed]
    return '; '.join(parts) if parts else 'it was writing no output'


def raise_keyboard_interrupt_on_sigterm() -> None:
    """
    Make SIGTERM and SIGINT end a command as Ctrl-C does (clean-up runs, exit 130).

    Python drops an exception raised while it runs a finaliser or a weakref callback (seen
    in CI: SIGTERM arriving inside importlib's module-lock callback, and the replay ran on to
    exit 0), and hands it to ``sys.unraisablehook``: there our own KeyboardInterrupt is
    remembered (and not printed), and :func:`raise_if_interrupted` raises it again before an
    output is moved into place and when the command returns, so a swallowed signal still
    ends the command as interrupted. One that arrived and was handled (``view`` ends on
    Ctrl-C as its normal stop) is not raised again.
    """
    def handler(signum: int, frame: object) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)
    signal.signal(signal.SIGTERM, handler)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, handler)
    printed = sys.unraisablehook

    def quiet_about_our_own(unraisable: object) -> None:
        err = getattr(unraisable, 'exc_value', None)
        if isinstance(err, KeyboardInterrupt) and str(err) in ('SIGTERM', 'SIGINT'):
            _signalled.append(str(err))     # ours, swallowed: raised again later
        else:
            printed(unraisable)             # not ours: Python's own "Exception ignored"
    sys.unraisablehook = quiet_about_our_own


def raise_if_interrupted() -> None:
    """Raise the KeyboardInterrupt of a signal whose own was swallowed by Python."""
    if _signalled:
        raise KeyboardInterrupt(_signalled[0])


def require_match(option: str, value: str, known: Iterable[str], where: str,
                  what: str = 'topic') -> None:
    """
    Refuse ``value`` of ``option`` unless it is one of ``known`` (one sentence, exit 2).

    Raises
    ------
    InputError
        Naming the option, the value, the input and what it does hold.

    """
    names = sorted(set(known))
    if value in names:
        return
    holds = f'its {what}s: {", ".join(names)}' if names else f'it holds no {what}'
    raise InputError(f'{option} {value}: {where} has no {what} of that name ({holds})')


def warn(command: str, sentence: str, stream: Optional[object] = None) -> None:
    """Print one WARN line on standard error: an empty answer that is legitimate."""
    print(f'fc-monitor {command}: WARN: {sentence}', file=stream or sys.stderr)


@contextlib.contextmanager
def expect_outputs(paths: Iterable[_PathLike]) -> Iterator[None]:
    """Count ``paths`` as being written (by worker processes) until the block ends."""
    expected = [Path(p) for p in paths]
    before = {p: p.exists() for p in expected}
    try:
        yield
    except BaseException:
        for path in expected:
            if path.exists() and not before[path]:
                _completed.append(path)
            else:
                _abandoned.append((path, before[path]))
        raise
    _completed.extend(p for p in expected if p.exists())
