"""Bags in every form rosbag2 writes, written by rosbags (an independent rosbag2 writer)."""

from pathlib import Path

from fc_monitor.replay.simulate import bag_messages
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

#: rosbag2's three ways of storing an MCAP bag, plus the chunk compression of MCAP itself
FORMS = ('none', 'file', 'message', 'storage')


def type_name(msg) -> str:
    """Return ``pkg/msg/Type`` of an rclpy message."""
    return type(msg).__module__.split('.')[0] + '/msg/' + type(msg).__name__


def serialized(scenario):
    """
    Return [(log time ns, topic, type, CDR)] of the scenario's inputs, serialized once.

    Once: rclpy leaves CDR padding bytes uninitialised, so serializing again may give
    other bytes for the same message.
    """
    topics = scenario.extra['topics']
    return [(t_ns, topics[key], type_name(msg), serialize_message(msg))
            for t_ns, key, msg in bag_messages(scenario)]


def write_bag(folder: Path, scenario, form: str = 'none', version: int = 9,
              messages=None) -> Path:
    """
    Write the scenario's inputs as a rosbag2 MCAP bag folder in one of :data:`FORMS`.

    The CDR is rclpy's (``messages`` from :func:`serialized`, default: serialized
    now); the bag (metadata.yaml, the MCAP file, its compression) is rosbags'
    rosbag2 Writer, with the message definitions and type hashes of Jazzy.
    """
    typestore = get_typestore(Stores.ROS2_JAZZY)
    writer = Writer(folder, version=version, storage_plugin=StoragePlugin.MCAP)
    if form != 'none':
        writer.set_compression(getattr(CompressionMode, form.upper()), CompressionFormat.ZSTD)
    with writer:
        connections = {}
        for t_ns, topic, msgtype, data in messages or serialized(scenario):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=typestore)
            writer.write(connections[topic], t_ns, data)
    return folder


def write_sqlite_bag(folder: Path, scenario) -> Path:
    """Write the scenario as a rosbag2 SQLite (``.db3``) bag folder."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    topics = scenario.extra['topics']
    with Writer(folder, version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        connections = {}
        for t_ns, key, msg in bag_messages(scenario):
            if key not in connections:
                connections[key] = writer.add_connection(topics[key], type_name(msg),
                                                         typestore=typestore)
            writer.write(connections[key], t_ns, serialize_message(msg))
    return folder
