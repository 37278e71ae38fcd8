"""
``fc-monitor recover``: make an MCAP file left unfinished by a crash readable again.

The file is read record by record as far as it goes; what it holds is written to a
finished file, and the command says how many messages it recovered per topic and
where the damaged file stops.
"""

import argparse
from dataclasses import replace
from pathlib import Path
from typing import Any, Dict

from fc_monitor.cli.common import print_json
from fc_monitor.cli.outputs import new_output
from fc_monitor.errors import LogError
from fc_monitor.log.recovery import default_output, recover, Recovery


def add_parser(sub: Any) -> None:
    """Register the sub-command."""
    p = sub.add_parser('recover', help='make an unfinished MCAP log (writer killed) readable',
                       description='Read an MCAP file that was never finished (no summary, '
                                   'no footer) as far as it goes and write what it holds '
                                   '(schemas, channels, messages, metadata) to a finished '
                                   'file.')
    p.add_argument('file', metavar='FILE', help='the damaged MCAP file')
    p.add_argument('--out', metavar='FILE',
                   help='the file to write (default: FILE with .recovered.mcap)')
    p.add_argument('--force', action='store_true', help='replace --out if it exists')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.set_defaults(run=run)


def summary(result: Recovery) -> Dict[str, Any]:
    """Return the result as plain data (the ``--json`` output)."""
    return {
        'source': str(result.source), 'output': str(result.output),
        'complete': result.complete, 'stopped_at_byte': result.stopped_at,
        'file_bytes': result.file_bytes, 'reason': result.reason,
        'message_count': result.message_count,
        'messages': [{'topic': t, 'type': result.types[t], 'count': n}
                     for t, n in sorted(result.messages.items())],
        'first_log_time_ns': result.first_log_time_ns,
        'last_log_time_ns': result.last_log_time_ns,
        'orphan_messages': result.orphans,
        'decompressed': {'file': result.file_compression,
                         'messages': result.decompressed_messages},
    }


def run(args: argparse.Namespace) -> int:
    """Recover and print."""
    out = Path(args.out) if args.out else default_output(args.file)
    if out.resolve() == Path(args.file).resolve():
        raise LogError(f'--out {out}: the recovered file would replace the damaged one; '
                       'choose another --out')
    with new_output(out, args.force) as partial:
        result = recover(args.file, partial)
    result = replace(result, output=out)
    if args.json:
        print_json(summary(result))
        return 0
    print(f'recovered {result.message_count} messages from {result.source} '
          f'into {result.output}')
    width = max((len(t) for t in result.messages), default=0)
    for topic, count in sorted(result.messages.items()):
        print(f'  {topic:<{width}}  {count:>8d}  {result.types[topic]}')
    if result.complete:
        print(f'{result.source} was a finished file ({result.file_bytes} bytes): '
              'nothing was lost')
    else:
        last = '' if result.last_log_time_ns is None else \
            f'; the last message recovered was logged at {result.last_log_time_ns * 1e-9:.3f} s'
        print(f'{result.source} stops at byte {result.stopped_at} of {result.file_bytes}: '
              f'{result.reason}{last}')
    if result.orphans:
        print(f'{result.orphans} messages had no channel record and were skipped')
    if result.file_compression or result.decompressed_messages:
        print(f'decompressed: {"the whole file (zstd), " if result.file_compression else ""}'
              f'{result.decompressed_messages} zstd-framed messages; {result.output} is plain '
              'MCAP')
    return 0
