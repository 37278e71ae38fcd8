"""The one address the operator's view listens on: checked, and as a client's URL."""

import ipaddress

from fc_monitor.errors import ViewError


def check_address(address: str, what: str = 'parameter view_address') -> str:
    """Return ``address`` if it is an IP address, else raise ViewError naming ``what``."""
    try:
        return str(ipaddress.ip_address(str(address).strip()))
    except ValueError:
        raise ViewError(
            f'{what} = {str(address)[:64]!r} is refused: expected an IP address of this '
            'machine (127.0.0.1: this machine only; the address of one of its networks; '
            '0.0.0.0: every network)') from None


def url(address: str, port: int) -> str:
    """Return the ``ws://`` address a client connects to."""
    host = f'[{address}]' if ':' in address else address
    return f'ws://{host}:{port}'
