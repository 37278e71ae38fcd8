"""
Reading rosbag2 MCAP bags: single files and bag directories, in log-time order.

What ``ros2 bag record`` leaves behind is read as a person would expect: every
topic of every file is listed (with its type, encoding and the QoS it was recorded
with), messages come as raw CDR bytes in log-time order across all files, chunks
may be uncompressed, zstd or lz4, and a file that was never finished (the
recorder was killed) is read record by record as far as it goes, with
:class:`FileStop` saying where it stopped.  The reader knows nothing of the
monitor: choosing and decoding topics is the caller's business.
"""

from dataclasses import dataclass
import heapq
import os
from pathlib import Path
from typing import Dict, Iterator, List, NamedTuple, Optional, Sequence, Tuple, Union

from fc_monitor.errors import LogError
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Footer, Message, Schema
from mcap.stream_reader import StreamReader
import yaml

MAGIC = b'\x89MCAP0\r\n'
METADATA_FILE = 'metadata.yaml'

PathLike = Union[str, 'os.PathLike[str]']


class BagError(LogError):
    """A path that is not a rosbag2 MCAP bag, or a bag that cannot be read at all."""


@dataclass(frozen=True)
class TopicRecord:
    """One topic of a bag, as its channel and schema records describe it."""

    name: str
    type_name: str                  # schema name, 'pkg/msg/Type' ('' without a schema)
    message_encoding: str           # 'cdr' for rosbag2
    schema_encoding: str            # 'ros2msg', 'ros2idl', '' ...
    offered_qos_profiles: str       # YAML as recorded ('' when not recorded)
    type_hash: str                  # 'RIHS01_...' ('' when not recorded)


class BagMessage(NamedTuple):
    """One recorded message: topic, times (ns since the epoch) and CDR bytes."""

    log_time_ns: int
    topic: str
    publish_time_ns: int
    data: bytes


@dataclass(frozen=True)
class FileStop:
    """Where reading an unfinished MCAP file stopped."""

    path: Path
    stopped_at_byte: int
    file_bytes: int
    reason: str
    messages: int                   # messages read from it
    last_log_time_ns: Optional[int]


class _File:
    """One MCAP file: its topics, and its messages in log-time order."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.topics: Dict[str, TopicRecord] = {}
        self.finished = False
        self.stop: Optional[FileStop] = None
        try:
            with open(path, 'rb') as f:
                magic = f.read(len(MAGIC))
                self.file_bytes = os.fstat(f.fileno()).st_size
                if magic != MAGIC:
                    raise BagError(f'{path} is not an MCAP file (it does not start with the '
                                   'MCAP magic bytes)')
                self._read_topics(f)
        except OSError as err:
            if isinstance(err, BagError):
                raise
            raise BagError(f'cannot read {path}: {err.strerror or err}') from err

    def _read_topics(self, f) -> None:
        try:
            summary = SeekingReader(f, validate_crcs=False).get_summary()
        except (McapError, ValueError, EOFError, OSError, KeyError):
            summary = None
        if summary is not None and summary.chunk_indexes:
            self.finished = True
            for channel in summary.channels.values():
                self._add(channel, summary.schemas.get(channel.schema_id))
            return
        # no summary (writer killed, or written without one): scan the records once
        f.seek(0)
        schemas: Dict[int, Schema] = {}
        for record, _ in self._records(f):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                self._add(record, schemas.get(record.schema_id))

    def _add(self, channel: Channel, schema: Optional[Schema]) -> None:
        if channel.topic in self.topics:
            return
        metadata = channel.metadata or {}
        self.topics[channel.topic] = TopicRecord(
            name=channel.topic, type_name=schema.name if schema else '',
            message_encoding=channel.message_encoding,
            schema_encoding=schema.encoding if schema else '',
            offered_qos_profiles=metadata.get('offered_qos_profiles', ''),
            type_hash=metadata.get('topic_type_hash', ''))

    def _records(self, f) -> Iterator[Tuple[object, int]]:
        """Yield (record, offset after it) from the start; note where a damaged file ends."""
        reason = ''
        stopped_at = 0
        messages, last = 0, None
        try:
            for record in StreamReader(f, skip_magic=False, validate_crcs=True).records:
                stopped_at = f.tell()
                if isinstance(record, Footer):
                    self.finished = True
                    break
                if isinstance(record, Message):
                    messages += 1
                    last = record.log_time if last is None else max(last, record.log_time)
                yield record, stopped_at
        except Exception as err:  # a torn or corrupt record: whatever it raises, stop there
            reason = ('the file ends inside a record: it was never finished'
                      if type(err).__name__ == 'EndOfFile' else
                      'from there on the bytes are not a readable MCAP record (a crash or '
                      'a full disk can leave them torn, or zeros)')
        if not self.finished and not reason:
            reason = 'the file has no footer: it was never finished'
        if reason:
            self.stop = FileStop(self.path, stopped_at, self.file_bytes, reason, messages, last)

    def messages(self) -> Iterator[BagMessage]:
        """Yield what the file holds, in log-time order when the file has an index."""
        with open(self.path, 'rb') as f:
            if self.finished:
                reader = SeekingReader(f, validate_crcs=False)
                for _, channel, m in reader.iter_messages(log_time_order=True):
                    yield BagMessage(m.log_time, channel.topic, m.publish_time, m.data)
                return
            # unfinished: the order the recorder wrote them in (its receive order)
            channels: Dict[int, str] = {}
            f.seek(0)
            for record, _ in self._records(f):
                if isinstance(record, Channel):
                    channels[record.id] = record.topic
                elif isinstance(record, Message) and record.channel_id in channels:
                    yield BagMessage(record.log_time, channels[record.channel_id],
                                     record.publish_time, record.data)


class Bag:
    """
    One or more rosbag2 MCAP bags read as one recording.

    Parameters
    ----------
    paths
        MCAP files and bag directories (``metadata.yaml`` and its files; a
        directory without one: every ``*.mcap`` in it, by name).

    Raises
    ------
    BagError
        A path that does not exist, is not an MCAP file, or is a directory
        holding no MCAP file.

    """

    def __init__(self, paths: Union[PathLike, Sequence[PathLike]]) -> None:
        if isinstance(paths, (str, os.PathLike)):
            paths = [paths]
        if not paths:
            raise BagError('no bag given')
        self.paths = [Path(p) for p in paths]
        self.files: List[_File] = [_File(f) for p in self.paths for f in mcap_files(p)]
        self.topics: Dict[str, TopicRecord] = {}
        self.conflicts: Dict[str, str] = {}     # topic -> why it cannot be used
        for file in self.files:
            for name, topic in file.topics.items():
                known = self.topics.setdefault(name, topic)
                if known.type_name != topic.type_name:
                    self.conflicts[name] = (f'recorded as {known.type_name} in one file and '
                                            f'{topic.type_name} in another')

    @property
    def stops(self) -> List[FileStop]:
        """Return where unfinished files stopped (complete after :meth:`messages`)."""
        return [f.stop for f in self.files if f.stop is not None]

    def messages(self) -> Iterator[BagMessage]:
        """Yield every message of every file, merged in log-time order."""
        if len(self.files) == 1:
            yield from self.files[0].messages()
            return
        yield from heapq.merge(*(f.messages() for f in self.files),
                               key=lambda m: m.log_time_ns)


def mcap_files(path: Path) -> List[Path]:
    """Return the MCAP files of a bag path: the file itself, or a directory's files."""
    if path.is_file():
        return [path]
    if not path.exists():
        raise BagError(f'{path} does not exist')
    if not path.is_dir():
        raise BagError(f'{path} is not a file or a directory')
    meta = path / METADATA_FILE
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(encoding='utf-8'))['rosbag2_bagfile_information']
            files = [path / str(p) for p in info.get('relative_file_paths') or []]
            storage = info.get('storage_identifier', 'mcap') or 'mcap'
        except (OSError, yaml.YAMLError, TypeError, KeyError) as err:
            reason = getattr(err, 'strerror', None) or ('not YAML' if isinstance(
                err, yaml.YAMLError) else 'no rosbag2_bagfile_information section')
            raise BagError(f'{meta} is not a rosbag2 metadata file ({reason})') from err
        if storage != 'mcap':
            raise BagError(f'{path} is a {storage} bag; only MCAP storage is read (convert it '
                           'with ros2 bag convert)')
        present = [f for f in files if f.is_file()]
        if present:
            return present
    found = sorted(path.glob('*.mcap'))
    if not found:
        raise BagError(f'{path} is not a bag directory (no {METADATA_FILE} naming MCAP files '
                       'and no .mcap file in it)')
    return found
