"""Rebuild a damaged bag (``orbit-gnc bag recover``): killed recorder or corrupted bytes.

A killed recorder leaves files without summary/footer and no (or a stale)
metadata.yaml; a corrupted file has a chunk (or summary) whose CRC no longer
matches. Every file is first walked record by record with every CRC checked
(:class:`orbit_gnc.bag.io.integrity.FileWalk`); a file is called intact only
when its footer, summary, data-section CRC and every chunk CRC are fine.
Any other file is re-written from its intact records: every chunk that
checks out (a damaged chunk costs only its own messages, the walk steps over
it), same schemas, channels (QoS and type hash metadata kept byte for byte;
taken from the trusted summary if the chunk that defined them is lost),
messages and metadata records, plus a fresh summary and ``rosbag2`` record.
What was dropped is named: chunk index, byte offset, log-time range and lost
message count where the message indexes tell it. The damaged original is
kept beside it as ``NAME_k.mcap.broken``. metadata.yaml is then rebuilt from
the channels of all files so that it matches them exactly.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Header, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer

from orbit_gnc.bag.io.bag_files import resolve_files
from orbit_gnc.bag.io.direct_stream import DirectStream
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.integrity import FileWalk
from orbit_gnc.bag.io.mcap_file_reader import FileSummary, check_start, read_summary
from orbit_gnc.bag.io.metadata_yaml import (
    ROS_DISTRO, FileStats, build_metadata, dump_serialized, write_metadata_yaml,
)
from orbit_gnc.bag.io.qos_yaml import parse_profiles
from orbit_gnc.bag.io.topic_record import TopicRecord

LIBRARY = 'orbit_gnc recovery'


@dataclass
class RecoveryReport:
    """What :func:`recover_bag` did.

    Attributes
    ----------
    rebuilt : list of str
        Files that were re-written (no valid summary, or damaged).
    intact : list of str
        Files that were already complete with every CRC valid.
    message_count : int
        Messages in the recovered bag.
    dropped : list of str
        One line per thing left out: ``FILE: chunk 3 at byte 41234 (log time
        a .. b s, 118 messages): CRC mismatch ...``, torn tails, messages of
        channels whose definition was lost.
    notes : list of str
        Other one-line remarks (e.g. an unusable metadata.yaml was replaced).
    """

    rebuilt: list[str]
    intact: list[str]
    message_count: int
    dropped: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _check(path: Path) -> FileWalk:
    """Walk ``path`` once with every CRC checked (no writing)."""
    walk = FileWalk(path)
    for rec in walk.records():
        if isinstance(rec, Header) and rec.profile != 'ros2':
            raise BagError(f"{path}: MCAP profile is {rec.profile!r}, expected 'ros2'")
    return walk


def _dropped_lines(path: Path, walk: FileWalk, orphans: int) -> list[str]:
    lines = [f'{path.name}: {line}' for line in walk.damage()]
    if walk.torn:
        lines.append(f'{path.name}: torn tail from byte {walk.tail_offset} '
                     f'({walk.size - (walk.tail_offset or 0)} bytes, the chunk being written '
                     'when the recorder stopped; message count unknown)')
    if orphans:
        lines.append(f'{path.name}: {orphans} messages on channels whose definition was '
                     'in a damaged chunk')
    return lines


def _rewrite(path: Path) -> tuple[FileSummary, FileWalk, int]:
    """Re-write ``path`` from its intact records; return its new summary, the walk, orphans."""
    tmp = path.with_name(path.name + '.recovering')
    if tmp.exists():
        tmp.unlink()
    stream = DirectStream(str(tmp))
    writer = Writer(stream, compression=CompressionType.ZSTD, enable_data_crcs=True)
    writer.start(profile='ros2', library=LIBRARY)
    schema_map: dict[int, int] = {}
    channel_map: dict[int, int] = {}
    schemas: dict[int, Schema] = {}
    topics: dict[int, TopicRecord] = {}
    counts: dict[int, int] = {}
    stats = FileStats(path.name)
    seen_header = False
    orphans = 0
    walk = FileWalk(path)

    def add_schema(rec: Schema) -> None:
        schemas[rec.id] = rec
        if rec.id not in schema_map:
            schema_map[rec.id] = writer.register_schema(rec.name, rec.encoding, rec.data)

    def add_channel(rec: Channel) -> None:
        if rec.id in channel_map:
            return
        if rec.schema_id and rec.schema_id not in schema_map \
                and rec.schema_id in walk.summary_schemas:
            add_schema(walk.summary_schemas[rec.schema_id])
        channel_map[rec.id] = writer.register_channel(
            rec.topic, rec.message_encoding, schema_map.get(rec.schema_id, 0),
            dict(rec.metadata))
        schema = schemas.get(rec.schema_id)
        topics[rec.id] = TopicRecord(
            rec.topic, schema.name if schema else '',
            parse_profiles(rec.metadata.get('offered_qos_profiles', '')),
            rec.metadata.get('topic_type_hash', ''), rec.message_encoding)
        counts[rec.id] = 0

    try:
        for rec in walk.records():
            if isinstance(rec, Header):
                seen_header = True
            elif isinstance(rec, Schema):
                add_schema(rec)
            elif isinstance(rec, Channel):
                add_channel(rec)
            elif isinstance(rec, Message):
                if rec.channel_id not in channel_map and rec.channel_id in walk.summary_channels:
                    add_channel(walk.summary_channels[rec.channel_id])
                cid = channel_map.get(rec.channel_id)
                if cid is None:
                    orphans += 1
                    continue
                writer.add_message(cid, rec.log_time, rec.data, rec.publish_time, rec.sequence)
                counts[rec.channel_id] += 1
                if stats.message_count == 0:
                    stats.start_ns = stats.end_ns = rec.log_time
                stats.start_ns = min(stats.start_ns, rec.log_time)
                stats.end_ns = max(stats.end_ns, rec.log_time)
                stats.message_count += 1
            elif isinstance(rec, Metadata) and rec.name != 'rosbag2':
                writer.add_metadata(rec.name, dict(rec.metadata))
        # Channels known only from the trusted summary (all their chunks lost) keep their topic.
        for ch in walk.summary_channels.values():
            add_channel(ch)
    except BaseException:
        stream.close()
        tmp.unlink()
        raise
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
    return read_summary(path), walk, orphans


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
    """Make every file of ``bag`` complete and CRC-valid and rewrite its metadata.yaml.

    Raises
    ------
    BagError
        If the bag cannot be read at all (missing, not MCAP, wrong profile,
        no readable header).
    """
    folder = Path(bag)
    rebuilt: list[str] = []
    intact: list[str] = []
    dropped: list[str] = []
    summaries: list[FileSummary] = []
    files, notes = resolve_files(folder)
    for path in files:
        check_start(path)
        walk = _check(path)
        summary = None
        if walk.intact:
            try:
                summary = read_summary(path)
            except BagError:
                summary = None
        if summary is not None:
            summaries.append(summary)
            intact.append(path.name)
            continue
        summary, walk, orphans = _rewrite(path)
        summaries.append(summary)
        rebuilt.append(path.name)
        dropped.extend(_dropped_lines(path, walk, orphans))
    summaries = [s for s in summaries if s.message_count or s is summaries[0]]
    if folder.is_dir():
        stats = [FileStats(s.path.name, s.start_ns, s.end_ns, s.message_count)
                 for s in summaries]
        scen = next((s.metadata['orbit_gnc_scenario'] for s in summaries
                     if 'orbit_gnc_scenario' in s.metadata), None)
        write_metadata_yaml(folder, build_metadata(
            _topics_of(summaries), stats,
            {'scenario_name': scen.get('name', '')} if scen else None))
    return RecoveryReport(rebuilt, intact, sum(s.message_count for s in summaries),
                          dropped, notes)
