"""
Message definitions and type hashes of installed ROS 2 interfaces, as rosbag2 stores them.

rosbag2 (``LocalMessageDefinitionSource``) puts the full text of a message type in
its MCAP schema: the ``.msg`` file of the type, then each type it depends on, once,
depth first in sorted order, each after a line of 80 ``=`` and a ``MSG: pkg/Type``
line. The type hash (``RIHS01_...``) is the one rosidl generated next to the
``.msg`` file. Both are read from the package's share directory, so a log
describes exactly the interfaces the monitor ran with.
"""

import functools
import json
import os
from pathlib import Path
import re
import sys
from typing import Any, Dict, Set, Tuple

from fc_monitor.errors import LogError

#: the line rosbag2 puts between the definitions of a type and of its dependencies
SEPARATOR = '=' * 80

#: a field type at the start of a line, as rosbag2 matches it (``pkg/Type`` in ``pkg/Type[] x``)
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')

_PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string'))

_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_NAME = re.compile(rf'^({_NAME})/(?:({_NAME})/)?({_NAME})$')

#: rosbag2's limit on nested definitions
_MAX_DEPTH = 50


def split_type_name(type_name: str) -> Tuple[str, str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into package, namespace and type."""
    match = _TYPE_NAME.match(type_name)
    if not match:
        raise LogError(f"message type {type_name!r} is not of the form 'pkg/msg/Type'")
    package, namespace, name = match.groups()
    return package, namespace or 'msg', name


def message_type_name(message: Any) -> str:
    """Return ``pkg/msg/Type`` of a ROS message object (``std_msgs/msg/Float64MultiArray``)."""
    cls = type(message)
    package = cls.__module__.split('.', 1)[0]
    return f'{package}/msg/{cls.__name__}'


@functools.lru_cache(maxsize=None)
def share_directory(package: str) -> Path:
    """
    Return the share directory of an installed ROS package.

    The ament index is asked first (a ROS installation, ``AMENT_PREFIX_PATH``); a
    virtual environment with the PyPI wheels has the same layout under its prefix.
    """
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except (ImportError, LookupError, OSError):
        pass
    for prefix in (sys.prefix, *os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
        marker = Path(prefix, 'share', 'ament_index', 'resource_index', 'packages', package)
        if prefix and marker.is_file():
            return Path(prefix, 'share', package)
    raise LogError(f'ROS package {package!r} is not installed (no share directory found in '
                   'the ament index or under this Python environment)')


def _read_interface(package: str, namespace: str, name: str, extension: str) -> str:
    path = share_directory(package) / namespace / f'{name}{extension}'
    try:
        return path.read_text(encoding='utf-8')
    except OSError as err:
        raise LogError(f'cannot read the definition of {package}/{namespace}/{name} '
                       f'({path}): {err.strerror or err}') from err


def _dependencies(text: str, package: str) -> Set[str]:
    deps = set()
    for match in _FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVES:
            continue
        deps.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return deps


@functools.lru_cache(maxsize=None)
def _definition(type_name: str) -> Tuple[str, Tuple[str, ...]]:
    package, namespace, name = split_type_name(type_name)
    text = _read_interface(package, namespace, name, '.msg')
    return text, tuple(sorted(_dependencies(text, package)))


@functools.lru_cache(maxsize=None)
def full_definition(type_name: str) -> str:
    """
    Return the ``ros2msg`` schema text of a type, byte for byte as rosbag2 builds it.

    Parameters
    ----------
    type_name
        ``pkg/msg/Type``, e.g. ``diagnostic_msgs/msg/DiagnosticArray``.

    Returns
    -------
    str
        The type's ``.msg`` text, then for each dependency not yet included
        (sorted, depth first): a newline, 80 ``=``, ``MSG: pkg/Type`` and its text.

    """
    seen: Set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth <= 0:
            raise LogError(f'the definition of {type_name} nests deeper than {_MAX_DEPTH} types')
        text, deps = _definition(name)
        parts = [text]
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                parts.append(f'\n{SEPARATOR}\nMSG: {dep}\n')
                parts.append(append(dep, depth - 1))
        return ''.join(parts)

    return append(type_name, _MAX_DEPTH)


@functools.lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """Return the ``RIHS01_...`` type description hash rosidl generated for ``type_name``."""
    package, namespace, name = split_type_name(type_name)
    text = _read_interface(package, namespace, name, '.json')
    canonical = f'{package}/{namespace}/{name}'
    try:
        hashes: Dict[str, str] = {
            entry['type_name']: entry['hash_string'] for entry in json.loads(text)['type_hashes']}
        return hashes[canonical]
    except (ValueError, KeyError, TypeError) as err:
        raise LogError(f'the type description of {canonical} holds no hash for it '
                       f'({share_directory(package)}/{namespace}/{name}.json)') from err
