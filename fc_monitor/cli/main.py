"""
Entry point of ``fc-monitor``: one sub-command per task.

Every sub-command has ``--help``, prints for people by default and for
machines with ``--json``. A bad argument, model file or configuration ends
the program with exit code 2 and one sentence on standard error, never a
traceback.
"""

import argparse
import difflib
import importlib
import re
import sys
from typing import List, Optional, Sequence

from fc_monitor import __version__
from fc_monitor.cli.common import print_model_warnings
from fc_monitor.cli.outputs import (EXIT_INTERRUPTED, interruption_note,
                                    raise_if_interrupted,
                                    raise_keyboard_interrupt_on_sigterm)
from fc_monitor.errors import FcMonitorError

#: exit code for bad input (arguments, files, configurations), as argparse uses
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one sentence, like the rest of the CLI."""

    def error(self, message: str) -> None:  # noqa: D102 - argparse's hook
        choice = re.search(r"invalid choice: '(.*)' \(choose from (.*)\)$", message)
        if choice:                    # a command or a value misspelt: the nearest one
            near = difflib.get_close_matches(
                choice.group(1), re.findall(r"'([^']*)'", choice.group(2)), n=1, cutoff=0.6)
            if near:
                message += f'; did you mean {near[0]}?'
        self.exit(EXIT_BAD_INPUT,
                  f'{self.prog}: error: {message} (see {self.prog} --help)\n')

    def parse_args(self, args=None, namespace=None):  # noqa: D102 - argparse's
        # argparse's own, but an unknown option is refused by the command it was given to,
        # with the nearest option that command has
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            command = self._commands.get(getattr(parsed, 'command', None), self)
            command.error(unrecognized(command, extras))
        return parsed


def unrecognized(parser: argparse.ArgumentParser, extras: List[str]) -> str:
    """Say which arguments ``parser`` does not know, with its nearest option to the first."""
    message = f'unrecognized arguments: {" ".join(extras)}'
    options = [o for action in parser._actions for o in action.option_strings
               if o.startswith('--')]
    for word in extras:
        if word.startswith('-'):
            near = difflib.get_close_matches(word.split('=', 1)[0], options, n=1, cutoff=0.6)
            if near:
                return f'{message}; did you mean {near[0]}?'
            break
    return message


#: the sub-commands in the order ``--help`` lists them; each is the module
#: ``fc_monitor.cli.<name>`` with ``add_parser(sub)``
COMMANDS = ('modes', 'sweep', 'assess', 'run', 'demo', 'recover', 'hydro', 'bench', 'replay',
            'play', 'simulate', 'report', 'response', 'limits', 'verify', 'view', 'window')


def command_of(argv: Sequence[str]) -> Optional[str]:
    """Return the sub-command ``argv`` asks for (None: none, or ``--help`` of them all)."""
    for word in argv:
        if word in ('-h', '--help'):
            return None
        if not word.startswith('-'):
            return word if word in COMMANDS else None
    return None


def build_parser(argv: Optional[Sequence[str]] = None) -> argparse.ArgumentParser:
    """
    Return the parser of ``fc-monitor`` and its sub-commands.

    Only the module of the command ``argv`` asks for is imported (each command starts in
    the time its own imports take, not all of them); the other commands are there by
    name, for argparse's choices. Without ``argv``, or without a command in it
    (``--help``, a misspelt one), every module is imported, so that the list says what
    each does.
    """
    parser = _Parser(
        prog='fc-monitor',
        description='Onboard resonance monitor for floating cranes (OMAE2011-49303 model).')
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', parser_class=_Parser)
    sub.required = True
    wanted = None if argv is None else command_of(argv)
    for name in COMMANDS:
        if wanted is None or name == wanted:
            importlib.import_module(f'fc_monitor.cli.{name}').add_parser(sub)
        else:
            sub.add_parser(name)              # its name only: another command was asked for
    parser._commands = dict(sub.choices)
    for command in sub.choices.values():
        command._commands = {}
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``fc-monitor`` with ``argv`` (default: the process arguments)."""
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(argv).parse_args(argv)
    if args.command != 'run':               # the node handles its own signals
        raise_keyboard_interrupt_on_sigterm()
    try:
        code = args.run(args) or 0
        raise_if_interrupted()
        print_model_warnings()
        return code
    except FcMonitorError as err:
        print_model_warnings(show=False)        # a refusal is one sentence
        print(f'fc-monitor {args.command}: error: {err}', file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as err:
        print_model_warnings(show=False)        # the note on the output is the one line
        how = str(err) or 'SIGINT'
        print(f'fc-monitor {args.command}: interrupted ({how}): {interruption_note()}',
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. `fc-monitor sweep | head`
        sys.stderr.close()
        return 0


if __name__ == '__main__':
    sys.exit(main())
