"""
The view process: the operator's view served beside the node, in a process of its own.

``python -m fc_monitor.view.process --fd N ...``, started by the node's
:class:`~fc_monitor.view.server.LiveView` (never by hand). It reads the model once from
its standard input (a pickle, at most :data:`MAX_MODEL_BYTES`), then the node's messages
from the socket ``N`` (``AF_UNIX``, ``SOCK_SEQPACKET``: one packet, one pickled batch of
``(key, message, log time ns, draw)``; of each message the fields the view reads, no ROS
types: :mod:`fc_monitor.view.pipe`). It turns them into frames with
:class:`~fc_monitor.view.state.ViewState` and logs them to the Foxglove SDK's server
(:mod:`fc_monitor.view.sdk`), which sends them to each client from threads of its own.

What it says back on the same socket, JSON, once a second and at once when it listens
or cannot: ``{"listening": port, "clients": n, "sent": n, ...}`` or ``{"error":
sentence}``. It ends when the node's end of the socket closes (the node ended, however)
or its parent is no longer the node; Ctrl-C in the node's terminal is the node's to
handle, so it ignores SIGINT. No ROS is imported here: the node's DDS stays in the node.
"""

import argparse
import json
import os
import pickle
import queue
import signal
import socket
import sys
import time
from typing import Any, Dict, List, Optional

from fc_monitor.view.address import url
from fc_monitor.view.pipe import DRAW, from_wire, MAX_MODEL_BYTES, MAX_PACKET_BYTES
from fc_monitor.view.state import ViewState

#: the process says how it goes this often, s (the node's sign that it is alive)
REPORT_PERIOD_S = 1.0
#: the view process's niceness: the node's threads come first when the cores are busy (a
#: process of its own: a niced view holds no lock the node waits for)
NICENESS = 10
#: ... and its scheduling policy where Linux has it: SCHED_IDLE, so that a thread of the
#: node (or of its DDS) that wakes takes the core from the view at once, not at the end
#: of the view's time slice (a niced process still keeps a core for a slice: the view's
#: p99 cost to the node, issue 25, BENCHMARKS.md)
POLICY = getattr(os, 'SCHED_IDLE', None)
#: it looks for clients that joined (to send them the latest) this often, s
POLL_S = 0.05


class ViewProcess:
    """
    The view's frames and the SDK's server, fed by the node through ``sock``.

    Parameters
    ----------
    sock : socket.socket
        This process's end of the node's socket pair.
    model : CraneModel
        The node's model (the scene's geometry).
    address : str
        The IP address to listen on (checked by the node).
    port : int
        TCP port (0: a free one).
    slew_joint, hoist_joint : str
        The node's joint names.

    """

    def __init__(self, sock: socket.socket, model: Any, address: str, port: int,
                 slew_joint: str, hoist_joint: str) -> None:
        self._sock = sock
        self._address = address
        self._port = port
        self._state = ViewState(model, slew_joint, hoist_joint)
        self._joined: 'queue.Queue[str]' = queue.Queue()
        self._clients: Dict[int, int] = {}
        self.taken = 0
        self.sent = 0
        self.resent = 0
        self.errors = 0
        self.last_error = ''
        self._channels: Any = None

    def report(self, **values: Any) -> None:
        """Say ``values`` to the node (JSON; dropped if the node does not read)."""
        try:
            self._sock.send(json.dumps(values).encode('utf-8'), socket.MSG_DONTWAIT)
        except OSError:
            pass                          # the node reads its statuses once a second

    def _counts(self) -> Dict[str, Any]:
        return {'clients': len(self._clients), 'taken': self.taken, 'sent': self.sent,
                'resent': self.resent, 'errors': self.errors, 'last_error': self.last_error}

    def serve(self) -> int:
        """Serve until the node ends; return the exit code (0)."""
        try:
            from fc_monitor.view import sdk       # the optional extra, only here
            import foxglove
        except ImportError as err:
            self.report(error='the optional extra view is not installed (pip install '
                        f"'fc_monitor[view]', the Foxglove SDK): {err}")
            return 0
        try:
            # the context is the channels' and the server's: kept as long as they are
            context = foxglove.Context()
            self._channels = sdk.ViewChannels(context, self._state.scene_of)
            server = sdk.start_server(context, self._address, self._port, _Listener(self))
        except (RuntimeError, OSError) as err:
            self.report(error=f'cannot listen on {url(self._address, self._port)}: {err}')
            return 0
        listening = int(server.port)
        try:
            self._loop(listening)
        finally:
            server.stop()
        return 0

    def _loop(self, listening: int) -> None:
        parent = os.getppid()
        buffer = bytearray(MAX_PACKET_BYTES)      # one buffer for every packet
        next_report = time.monotonic()
        while True:
            now = time.monotonic()
            if now >= next_report:
                self.report(listening=listening, **self._counts())
                next_report = now + REPORT_PERIOD_S
            self._sock.settimeout(max(0.0, min(POLL_S, next_report - now)))
            try:
                size: Optional[int] = self._sock.recv_into(buffer)
            except socket.timeout:
                size = None
            except OSError:
                return                    # the node's end is gone
            if size == 0 or os.getppid() != parent:
                return                    # the node ended (it sends no empty packet)
            if size:
                self._take(memoryview(buffer)[:size])
            while not self._joined.empty():
                self._resend(self._joined.get_nowait())

    def _take(self, data: memoryview) -> None:
        """Turn one packet of the node's messages into frames and send them."""
        try:
            batch = pickle.loads(data)
        except Exception as err:  # noqa: B902 - a packet that does not read
            self._failed(err)
            return
        state = self._state
        for key, msg, time_ns, draw in batch:
            try:
                if key == DRAW:
                    frames = state.flush()
                else:
                    self.taken += 1
                    frames = state.offer(key, from_wire(key, msg), time_ns, draw=draw)
                for frame in frames:
                    self.sent += self._channels.send(frame)
            except Exception as err:  # noqa: B902 - the view never stops on one message
                self._failed(err)

    def _resend(self, topic: str) -> None:
        """Send a client that joined the latest frame of ``topic``."""
        channel = self._channels.by_topic.get(topic)
        try:
            for frame in ([] if channel is None else self._state.latest(channel)):
                self.resent += self._channels.send(frame)
        except Exception as err:  # noqa: B902
            self._failed(err)

    def _failed(self, err: BaseException) -> None:
        self.errors += 1
        self.last_error = f'{type(err).__name__}: {str(err)[:200]}'

    def subscribed(self, client_id: int, topic: str, joined: bool) -> None:
        """Count a client's (un)subscription (the SDK's thread); a joiner gets the latest."""
        n = self._clients.get(client_id, 0) + (1 if joined else -1)
        if n > 0:
            self._clients[client_id] = n
        else:
            self._clients.pop(client_id, None)
        if joined:
            self._joined.put(topic)


class _Listener:
    """The SDK's server listener: subscriptions counted, a joiner sent the latest."""

    def __init__(self, view: ViewProcess) -> None:
        self._view = view

    def on_subscribe(self, client: Any, channel: Any) -> None:  # noqa: D102 - the SDK's
        self._view.subscribed(client.id, channel.topic, True)

    def on_unsubscribe(self, client: Any, channel: Any) -> None:  # noqa: D102 - the SDK's
        self._view.subscribed(client.id, channel.topic, False)


def idle_priority() -> bool:
    """
    Run this process's threads at :data:`NICENESS` and :data:`POLICY`; say if they are.

    On Linux both belong to a thread: the ones already running (numpy's BLAS threads,
    started at import) are set one by one, and those started later take the main
    thread's.
    """
    try:
        tasks = [int(t) for t in os.listdir('/proc/self/task')]
    except OSError:
        tasks = [0]                        # not Linux: this thread
    done = True
    for tid in tasks:
        try:
            os.setpriority(os.PRIO_PROCESS, tid, max(NICENESS,
                                                     os.getpriority(os.PRIO_PROCESS, tid)))
            if POLICY is not None:
                os.sched_setscheduler(tid, POLICY, os.sched_param(0))
        except (OSError, AttributeError):
            done = False                   # ended meanwhile, refused, or not Linux
    return done and POLICY is not None


def main(argv: Optional[List[str]] = None) -> int:
    """Run the view process (the node starts it: :func:`fc_monitor.view.pipe.command`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # Ctrl-C is the node's; it ends us
    idle_priority()
    parser = argparse.ArgumentParser(prog='fc_monitor.view.process')
    parser.add_argument('--fd', type=int, required=True)
    parser.add_argument('--address', required=True)
    parser.add_argument('--port', type=int, required=True)
    parser.add_argument('--slew-joint', required=True)
    parser.add_argument('--hoist-joint', required=True)
    args = parser.parse_args(argv)
    sock = socket.socket(fileno=args.fd)
    model = pickle.loads(sys.stdin.buffer.read(MAX_MODEL_BYTES))
    view = ViewProcess(sock, model, args.address, args.port, args.slew_joint,
                       args.hoist_joint)
    return view.serve()


if __name__ == '__main__':
    sys.exit(main())
