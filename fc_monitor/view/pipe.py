"""
The hand-off between the node and its view process: what both ends agree on.

One ``AF_UNIX`` ``SOCK_SEQPACKET`` socket pair: the node sends pickled batches of
``(key, message, log time ns, draw)`` (``draw`` False: a slot's newest, kept for the
next :data:`DRAW` item), at most :data:`MAX_PACKET_BYTES` each; the view process answers
with JSON statuses. The model goes once on the view process's standard input.
"""

import sys
from typing import List

#: one packet of the node's messages is at most this large, bytes (the node drops larger)
MAX_PACKET_BYTES = 1 << 20
#: the model the node sends on the standard input is at most this large, bytes
MAX_MODEL_BYTES = 64 << 20
#: the batch item that ends a period of the node's slots: draw what was kept back
DRAW = 'draw'


def command(fd: int, address: str, port: int, slew_joint: str, hoist_joint: str) -> List[str]:
    """Return the command line of a view process on socket ``fd``."""
    return [sys.executable, '-m', 'fc_monitor.view.process', '--fd', str(fd),
            '--address', address, '--port', str(port), '--slew-joint', slew_joint,
            '--hoist-joint', hoist_joint]
