"""Rebuild a bag whose recorder was killed (``orbit-gnc bag recover``).

A killed recorder leaves files without summary/footer and no (or a stale)
metadata.yaml. Each such file is re-written from the records before its
torn tail (everything up to the last complete chunk): same schemas, channels
(QoS and type hash metadata kept byte for byte), messages and metadata
records, plus a fresh summary and ``rosbag2`` record. The damaged original
is kept beside it as ``NAME_k.mcap.broken``. metadata.yaml is then rebuilt
from the channels of all files so that it matches them exactly.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer

from orbit_gnc.bag.bag_files import mcap_files
from orbit_gnc.bag.direct_stream import DirectStream
from orbit_gnc.bag.errors import BagError
from orbit_gnc.bag.mcap_file_reader import FileSummary, read_summary, scan_records
from orbit_gnc.bag.metadata_yaml import (
    ROS_DISTRO, FileStats, build_metadata, dump_serialized, write_metadata_yaml,
)
from orbit_gnc.bag.qos_yaml import parse_profiles
from orbit_gnc.bag.topic_record import TopicRecord

LIBRARY = 'orbit_gnc recovery'


@dataclass
class RecoveryReport:
    """What :func:`recover_bag` did.

    Attributes
    ----------
    rebuilt : list of str
        Files that were re-written (had no valid summary).
    intact : list of str
        Files that were already complete.
    message_count : int
        Messages in the recovered bag.
    """

    rebuilt: list[str]
    intact: list[str]
    message_count: int


def _rewrite(path: Path) -> FileSummary:
    """Re-write ``path`` from its readable records; return its new summary."""
    tmp = path.with_name(path.name + '.recovering')
    if tmp.exists():
        tmp.unlink()
    stream = DirectStream(str(tmp))
    writer = Writer(stream, compression=CompressionType.ZSTD)
    writer.start(profile='ros2', library=LIBRARY)
    schema_map: dict[int, int] = {}
    channel_map: dict[int, int] = {}
    schemas: dict[int, Schema] = {}
    topics: dict[int, TopicRecord] = {}
    counts: dict[int, int] = {}
    stats = FileStats(path.name)
    seen_header = False
    for rec in scan_records(path):
        seen_header = seen_header or type(rec).__name__ == 'Header'
        if isinstance(rec, Schema):
            schemas[rec.id] = rec
            if rec.id not in schema_map:
                schema_map[rec.id] = writer.register_schema(rec.name, rec.encoding, rec.data)
        elif isinstance(rec, Channel):
            if rec.id not in channel_map:
                channel_map[rec.id] = writer.register_channel(
                    rec.topic, rec.message_encoding, schema_map.get(rec.schema_id, 0),
                    dict(rec.metadata))
                schema = schemas.get(rec.schema_id)
                topics[rec.id] = TopicRecord(
                    rec.topic, schema.name if schema else '',
                    parse_profiles(rec.metadata.get('offered_qos_profiles', '')),
                    rec.metadata.get('topic_type_hash', ''), rec.message_encoding)
                counts[rec.id] = 0
        elif isinstance(rec, Message):
            cid = channel_map.get(rec.channel_id)
            if cid is not None:
                writer.add_message(cid, rec.log_time, rec.data, rec.publish_time, rec.sequence)
                counts[rec.channel_id] += 1
                if stats.message_count == 0:
                    stats.start_ns = stats.end_ns = rec.log_time
                stats.start_ns = min(stats.start_ns, rec.log_time)
                stats.end_ns = max(stats.end_ns, rec.log_time)
                stats.message_count += 1
        elif isinstance(rec, Metadata) and rec.name != 'rosbag2':
            writer.add_metadata(rec.name, dict(rec.metadata))
    if not seen_header:
        stream.close()
        tmp.unlink()
        raise BagError(f'{path}: no readable MCAP header, nothing to recover')
    per_file = build_metadata([(topics[c], counts[c]) for c in topics], [stats])
    writer.add_metadata('rosbag2', {'serialized_metadata': dump_serialized(per_file),
                                    'ROS_DISTRO': ROS_DISTRO})
    writer.finish()
    stream.close()
    os.replace(path, path.with_name(path.name + '.broken'))
    os.replace(tmp, path)
    return read_summary(path)


def _topics_of(files: list[FileSummary]) -> list[tuple[TopicRecord, int]]:
    """Topics in first-appearance order with total counts (from channel metadata)."""
    order: dict[tuple[str, str], list] = {}
    for fs in files:
        for cid, ch in fs.channels.items():
            key = (ch.topic, ch.type_name)
            if key not in order:
                order[key] = [TopicRecord(
                    ch.topic, ch.type_name,
                    parse_profiles(ch.metadata.get('offered_qos_profiles', '')),
                    ch.metadata.get('topic_type_hash', ''), ch.encoding), 0]
            order[key][1] += fs.counts.get(cid, 0)
    return [(t, n) for t, n in order.values()]


def recover_bag(bag: str | Path) -> RecoveryReport:
    """Make every file of ``bag`` complete and rewrite its metadata.yaml.

    Raises
    ------
    BagError
        If the bag cannot be read at all.
    """
    folder = Path(bag)
    rebuilt: list[str] = []
    intact: list[str] = []
    summaries: list[FileSummary] = []
    for path in mcap_files(folder):
        try:
            summaries.append(read_summary(path))
            intact.append(path.name)
        except BagError as exc:
            if 'truncated' not in str(exc) and 'no summary' not in str(exc) \
                    and 'corrupt' not in str(exc):
                raise
            summaries.append(_rewrite(path))
            rebuilt.append(path.name)
    summaries = [s for s in summaries if s.message_count or s is summaries[0]]
    if folder.is_dir():
        stats = [FileStats(s.path.name, s.start_ns, s.end_ns, s.message_count)
                 for s in summaries]
        scen = next((s.metadata['orbit_gnc_scenario'] for s in summaries
                     if 'orbit_gnc_scenario' in s.metadata), None)
        write_metadata_yaml(folder, build_metadata(
            _topics_of(summaries), stats,
            {'scenario_name': scen.get('name', '')} if scen else None))
    return RecoveryReport(rebuilt, intact, sum(s.message_count for s in summaries))

