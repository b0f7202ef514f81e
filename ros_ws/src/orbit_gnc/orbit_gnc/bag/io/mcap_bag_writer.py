"""rosbag2-layout MCAP bag writer (no ROS dependency; records raw CDR bytes).

Layout: a folder ``NAME/`` holding ``metadata.yaml`` and ``NAME_0.mcap``,
``NAME_1.mcap`` ... (split by size or duration as rosbag2 does). Each file:
profile ``ros2``; schemas ``ros2msg`` with the complete definition; channels
``cdr`` with ``offered_qos_profiles`` and ``topic_type_hash``; zstd chunks,
message indexes, summary; a ``rosbag2`` metadata record at close, and an
``orbit_gnc_scenario`` record at open when a scenario is given.

Chunking is mcap's own (public ``mcap.writer.Writer`` only): a chunk closes
when it reaches ``chunk_size_bytes`` (inside ``add_message``) or, at low
message rates, when :meth:`BagWriter.flush_stale` finds it older than
``chunk_interval_s`` and calls ``Writer.flush()``, which finishes the pending
chunk the same way (chunk CRC, message indexes, chunk index, data-section
CRC). Records reach the file unbuffered (:mod:`.direct_stream`), so a SIGKILL
loses at most the chunk still being built.
"""
from __future__ import annotations

import time
from pathlib import Path

from mcap.writer import CompressionType, Writer

from orbit_gnc.bag.io.direct_stream import DirectStream
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.metadata_yaml import (
    ROS_DISTRO, FileStats, build_metadata, dump_serialized, write_metadata_yaml,
)
from orbit_gnc.bag.io.msg_definition import full_definition
from orbit_gnc.bag.io.qos_yaml import dump_profiles
from orbit_gnc.bag.io.topic_record import TopicRecord

LIBRARY = 'orbit_gnc mcap_bag_writer'
SCENARIO_RECORD = 'orbit_gnc_scenario'
COMPRESSIONS = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}


class BagWriter:
    """Write a rosbag2 MCAP bag folder.

    Parameters
    ----------
    folder : str or Path
        Bag folder to create; must not exist or be empty.
    max_bag_size_bytes : int
        Split when the current file reaches this size [B]; 0 = never.
    max_bag_duration_s : float
        Split when a file spans this much log time [s]; 0 = never.
    compression : str
        Chunk compression: ``zstd`` (default), ``lz4`` or ``none``.
    chunk_size_bytes : int
        Uncompressed chunk size [B] at which a chunk is closed.
    chunk_interval_s : float
        A non-empty chunk older than this [s] is closed by :meth:`flush_stale`,
        bounding what a SIGKILL can lose at low message rates.
    scenario : dict of str to str, optional
        Stored as the ``orbit_gnc_scenario`` metadata record in every file.
    """

    def __init__(self, folder: str | Path, *, max_bag_size_bytes: int = 0,
                 max_bag_duration_s: float = 0.0, compression: str = 'zstd',
                 chunk_size_bytes: int = 1 << 20, chunk_interval_s: float = 1.0,
                 scenario: dict[str, str] | None = None) -> None:
        self.folder = Path(folder)
        if compression not in COMPRESSIONS:
            raise BagError(f'compression {compression!r} not in {sorted(COMPRESSIONS)}')
        if self.folder.exists() and any(self.folder.iterdir()):
            raise BagError(f'bag folder {self.folder} exists and is not empty')
        self.folder.mkdir(parents=True, exist_ok=True)
        self.name = self.folder.name
        self.max_size = int(max_bag_size_bytes)
        self.max_duration_ns = int(max_bag_duration_s * 1e9)
        self.compression = COMPRESSIONS[compression]
        self.chunk_size = int(chunk_size_bytes)
        self.chunk_interval_s = float(chunk_interval_s)
        self.scenario = dict(scenario or {})
        self.topics: list[TopicRecord] = []
        self.total_counts: list[int] = []
        self.files: list[FileStats] = []
        self._writer: Writer | None = None
        self._stream: DirectStream | None = None
        self._channel_ids: list[int] = []   # topic index -> channel id in current file
        self._schema_ids: dict[str, int] = {}
        self._file_counts: list[int] = []
        self._chunk_opened_s = 0.0
        self._chunk_has_data = False
        self._pending_bytes = 0
        self._open_file()

    # -- files ---------------------------------------------------------------
    def _open_file(self) -> None:
        stats = FileStats(path=f'{self.name}_{len(self.files)}.mcap')
        self.files.append(stats)
        self._stream = DirectStream(str(self.folder / stats.path))
        # Data-section CRC on: it also covers what chunk CRCs do not (the
        # scenario metadata record, message indexes, chunk headers).
        self._writer = Writer(self._stream, chunk_size=self.chunk_size,
                              compression=self.compression, enable_data_crcs=True)
        self._writer.start(profile='ros2', library=LIBRARY)
        self._schema_ids = {}
        self._channel_ids = []
        self._file_counts = [0] * len(self.topics)
        if self.scenario:
            self._writer.add_metadata(SCENARIO_RECORD, self.scenario)
        for topic in self.topics:
            self._channel_ids.append(self._register(topic))
        self._chunk_has_data = False
        self._pending_bytes = 0

    def _register(self, topic: TopicRecord) -> int:
        assert self._writer is not None
        sid = self._schema_ids.get(topic.type_name)
        if sid is None:
            text = full_definition(topic.type_name)
            sid = self._writer.register_schema(topic.type_name, 'ros2msg', text.encode())
            self._schema_ids[topic.type_name] = sid
        return self._writer.register_channel(
            topic.name, topic.serialization_format, sid,
            {'offered_qos_profiles': dump_profiles(topic.qos_profiles),
             'topic_type_hash': topic.type_hash})

    def _close_file(self) -> None:
        assert self._writer is not None and self._stream is not None
        stats = self.files[-1]
        per_file = build_metadata(list(zip(self.topics, self._file_counts)), [stats],
                                  self.scenario and {'scenario_name':
                                                     self.scenario.get('name', '')})
        self._writer.add_metadata('rosbag2', {'serialized_metadata': dump_serialized(per_file),
                                              'ROS_DISTRO': ROS_DISTRO})
        self._writer.finish()
        self._stream.close()
        self._writer = None
        self._stream = None

    # -- public API ----------------------------------------------------------
    def add_topic(self, topic: TopicRecord) -> int:
        """Add a topic (one channel per file); return its index for :meth:`write`."""
        self.topics.append(topic)
        self.total_counts.append(0)
        self._file_counts.append(0)
        self._channel_ids.append(self._register(topic))
        return len(self.topics) - 1

    def write(self, topic_index: int, log_time_ns: int, data: bytes,
              publish_time_ns: int | None = None) -> None:
        """Append one serialized (CDR) message.

        Parameters
        ----------
        topic_index : int
            From :meth:`add_topic`.
        log_time_ns : int
            Receive time [ns since epoch].
        data : bytes
            The CDR bytes exactly as received.
        publish_time_ns : int, optional
            Send time [ns]; defaults to ``log_time_ns``.
        """
        stats = self.files[-1]
        if stats.message_count and self._should_split(stats, log_time_ns):
            self._close_file()
            self._open_file()
            stats = self.files[-1]
        assert self._writer is not None
        if not self._chunk_has_data:
            self._chunk_opened_s = time.monotonic()
            self._chunk_has_data = True
        before = self._stream.tell() if self._stream else 0
        self._writer.add_message(self._channel_ids[topic_index], log_time_ns, data,
                                 log_time_ns if publish_time_ns is None else publish_time_ns)
        # Message record: 1 opcode + 8 length + 22 fixed + payload.
        self._pending_bytes += 31 + len(data)
        if self._stream is not None and self._stream.tell() != before:
            self._chunk_has_data = False   # the writer just closed a chunk
            self._pending_bytes = 0
        if stats.message_count == 0:
            stats.start_ns = stats.end_ns = log_time_ns
        else:
            stats.start_ns = min(stats.start_ns, log_time_ns)
            stats.end_ns = max(stats.end_ns, log_time_ns)
        stats.message_count += 1
        self._file_counts[topic_index] += 1
        self.total_counts[topic_index] += 1

    def _should_split(self, stats: FileStats, log_time_ns: int) -> bool:
        # The pending chunk counts uncompressed, so splits may come early for
        # compressible data but a file never grows far past the limit.
        if (self.max_size and self._stream is not None
                and self._stream.tell() + self._pending_bytes >= self.max_size):
            return True
        return bool(self.max_duration_ns and log_time_ns - stats.start_ns >= self.max_duration_ns)

    def flush_stale(self) -> bool:
        """Close the pending chunk if it is older than ``chunk_interval_s``; return True if so."""
        if (self._writer is None or not self._chunk_has_data
                or time.monotonic() - self._chunk_opened_s < self.chunk_interval_s):
            return False
        # Public ``Writer.flush()``: finishes the chunk in progress (CRC,
        # message indexes, chunk index, data-section CRC) exactly as a full
        # chunk is finished, writes it and flushes the stream (a no-op here).
        self._writer.flush()
        self._chunk_has_data = False
        self._pending_bytes = 0
        return True

    def metadata(self) -> dict:
        """The current ``metadata.yaml`` content (inner dict)."""
        custom = {'scenario_name': self.scenario.get('name', '')} if self.scenario else None
        return build_metadata(list(zip(self.topics, self.total_counts)), self.files, custom)

    def close(self) -> None:
        """Finish the current file (summary, footer) and write metadata.yaml."""
        if self._writer is not None:
            self._close_file()
            write_metadata_yaml(self.folder, self.metadata())

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(self.total_counts)

    @property
    def bytes_written(self) -> int:
        """Bytes in finished files plus the current file's written part [B]."""
        done = sum((self.folder / f.path).stat().st_size for f in self.files[:-1])
        return done + (self._stream.tell() if self._stream else 0)
