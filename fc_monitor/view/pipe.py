"""
The hand-off between the node and its view process: what both ends agree on.

One ``AF_UNIX`` ``SOCK_SEQPACKET`` socket pair: the node sends pickled batches of
``(key, message, log time ns, draw)`` (``draw`` False: a slot's newest, kept for the
next :data:`DRAW` item), at most :data:`MAX_PACKET_BYTES` each; the view process answers
with JSON statuses. The model goes once on the view process's standard input.

A message crosses as the few fields the view reads (:func:`to_wire`: tuples and lists,
cheap to pickle, no ROS types) and is read there as an object with those fields
(:func:`from_wire`), which :mod:`fc_monitor.view.records` reads as it reads the node's.
"""

import sys
from types import SimpleNamespace
from typing import Any, List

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


def to_wire(key: str, msg: Any) -> Any:
    """Return the fields of one of the node's messages that the view reads (plain data)."""
    if key == 'joint_states':
        return list(msg.name), list(msg.position)
    if key in ('natural_frequencies', 'response'):
        return list(msg.data)
    if key == 'resonance_alert':
        return (msg.level, msg.name, msg.message, msg.hardware_id,
                [(kv.key, kv.value) for kv in msg.values])
    if key == 'wave_spectrum':
        return [(d.label, d.size, d.stride) for d in msg.layout.dim], list(msg.data)
    raise ValueError(f'the view reads no message {key!r}')


def from_wire(key: str, data: Any) -> Any:
    """Return what :func:`to_wire` made as an object with the message's fields."""
    if key == 'joint_states':
        return SimpleNamespace(name=data[0], position=data[1])
    if key in ('natural_frequencies', 'response'):
        return SimpleNamespace(data=data)
    if key == 'resonance_alert':
        level, name, message, hardware_id, values = data
        return SimpleNamespace(level=level, name=name, message=message,
                               hardware_id=hardware_id,
                               values=[SimpleNamespace(key=k, value=v) for k, v in values])
    if key == 'wave_spectrum':
        dims, values = data
        return SimpleNamespace(layout=SimpleNamespace(dim=[
            SimpleNamespace(label=label, size=size, stride=stride)
            for label, size, stride in dims]), data=values)
    raise ValueError(f'the view reads no message {key!r}')
