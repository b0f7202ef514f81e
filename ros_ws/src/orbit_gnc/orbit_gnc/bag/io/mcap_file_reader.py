"""Read and validate one ``ros2``-profile MCAP file.

Two paths: :func:`read_summary` uses the summary section (fast, needs a
cleanly closed file); :func:`scan_records` streams every record from the
start and stops quietly at a truncated tail, so a file whose recorder was
killed is readable up to its last complete chunk.

CRCs are checked on every read: :func:`read_summary` checks the summary CRC
and the data-section CRC (one ``zlib.crc32`` pass over the file, see
:mod:`orbit_gnc.bag.io.integrity`), :func:`iter_messages` and the scans check
each chunk's CRC as they decompress it. A mismatch is a one-line
:class:`BagError` naming the file and the chunk (index, byte offset,
log-time range), never silently changed data.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, SeekingReader
from mcap.records import Channel, Header, Message, Metadata, Schema

from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.integrity import MAGIC, FileWalk, check_file_crcs

HINT = "run 'orbit-gnc bag verify' for every damaged chunk, 'orbit-gnc bag recover' to salvage"


def corrupt_error(path: Path, lines: list[str]) -> BagError:
    """One-line :class:`BagError` for a damaged file: the first damage, and how many more."""
    more = f' (+{len(lines) - 1} more)' if len(lines) > 1 else ''
    return BagError(f'{path}: corrupt MCAP: {lines[0]}{more} - {HINT}')


def locate_damage(path: Path) -> list[str]:
    """Walk ``path`` checking every chunk; one line per damaged chunk / CRC problem."""
    walk = FileWalk(path)
    for _rec in walk.records():
        pass
    lines = walk.damage()
    if walk.torn:
        lines.append(f'file ends early at byte {walk.tail_offset} ({walk.tail})')
    return lines


@dataclass
class ChannelInfo:
    """One MCAP channel with its schema."""

    id: int
    topic: str
    type_name: str
    encoding: str
    metadata: dict[str, str]
    schema_encoding: str
    schema_text: str


@dataclass
class FileSummary:
    """What one file holds (from its summary or from a scan).

    Attributes
    ----------
    counts : dict
        Channel id -> message count.
    start_ns, end_ns : int
        Earliest and latest log time [ns]; 0 when empty.
    complete : bool
        True when the file has a valid summary and footer.
    """

    path: Path
    channels: dict[int, ChannelInfo] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start_ns: int = 0
    end_ns: int = 0
    message_count: int = 0
    chunk_count: int = 0
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    complete: bool = False
    library: str = ''


def _channel(ch: Channel, schemas: dict[int, Schema]) -> ChannelInfo:
    schema = schemas.get(ch.schema_id)
    return ChannelInfo(ch.id, ch.topic, schema.name if schema else '', ch.message_encoding,
                       dict(ch.metadata), schema.encoding if schema else '',
                       schema.data.decode('utf-8', 'replace') if schema else '')


def check_start(path: Path) -> None:
    """Raise :class:`BagError` unless ``path`` starts like an MCAP file."""
    try:
        size = path.stat().st_size
        with path.open('rb') as f:
            head = f.read(len(MAGIC))
    except OSError as exc:
        raise BagError(f'{path}: cannot read ({exc.strerror})') from None
    if size == 0:
        raise BagError(f'{path}: empty file')
    if head != MAGIC:
        raise BagError(f'{path}: not an MCAP file (bad magic)')


def _check_profile(path: Path, header: Header) -> None:
    if header.profile != 'ros2':
        raise BagError(f'{path}: MCAP profile is {header.profile!r}, expected \'ros2\'')


def has_footer(path: Path) -> bool:
    """True when the file ends with the closing magic (the recorder finished it)."""
    with path.open('rb') as f:
        f.seek(0, 2)
        if f.tell() < 2 * len(MAGIC):
            return False
        f.seek(-len(MAGIC), 2)
        return f.read() == MAGIC


def read_summary(path: str | Path) -> FileSummary:
    """Summarise a cleanly closed file from its summary section.

    Raises
    ------
    BagError
        Empty, non-MCAP, wrong-profile, truncated or corrupt file.
    """
    path = Path(path)
    check_start(path)
    if not has_footer(path):
        raise BagError(f'{path}: truncated MCAP (no footer; recorder killed?) - '
                       "run 'orbit-gnc bag recover'")
    try:
        problems = check_file_crcs(path)
    except OSError as exc:
        raise BagError(f'{path}: cannot read ({exc.strerror})') from None
    if problems:
        # Name the damaged chunk(s) if the walk finds them; else the CRC line itself.
        located = [line for line in locate_damage(path) if 'data section CRC' not in line]
        raise corrupt_error(path, located or problems)
    try:
        with path.open('rb') as f:
            reader = SeekingReader(f, validate_crcs=True)
            header = reader.get_header()
            _check_profile(path, header)
            summary = reader.get_summary()
            if summary is None:
                raise BagError(f'{path}: MCAP has no summary section - run \'orbit-gnc bag recover\'')
            out = FileSummary(path=path, complete=True, library=header.library)
            for ch in summary.channels.values():
                out.channels[ch.id] = _channel(ch, summary.schemas)
            stats = summary.statistics
            if stats is not None:
                out.counts = dict(stats.channel_message_counts)
                out.message_count = stats.message_count
                out.chunk_count = stats.chunk_count
                if stats.message_count:
                    out.start_ns, out.end_ns = stats.message_start_time, stats.message_end_time
            for rec in reader.iter_metadata():
                out.metadata[rec.name] = dict(rec.metadata)
            return out
    except BagError:
        raise
    except (McapError, struct.error, ValueError, KeyError, EOFError, OSError) as exc:
        raise BagError(f'{path}: corrupt MCAP ({type(exc).__name__}: {exc})') from None


def scan_records(path: str | Path) -> Iterator[object]:
    """Yield records from the start of ``path`` (chunks expanded, CRC-checked).

    Stops quietly at a torn tail (killed writer): the last yielded item is
    never a partial record. Profile and magic are checked first.

    Raises
    ------
    BagError
        A damaged chunk or record (CRC mismatch, undecodable), named by
        index, byte offset and log-time range; raised when the walk is over.
    """
    path = Path(path)
    check_start(path)
    walk = FileWalk(path)
    for rec in walk.records():
        if isinstance(rec, Header):
            _check_profile(path, rec)
        yield rec
    if walk.damage():
        raise corrupt_error(path, walk.damage())


def scan_file(path: str | Path, with_messages: bool = False) -> tuple[FileSummary, list]:
    """Scan a possibly truncated file record by record.

    Returns
    -------
    summary : FileSummary
        ``complete`` is False (scans do not trust a footer).
    messages : list of (channel_id, log_time_ns, publish_time_ns, sequence, bytes)
        Only when ``with_messages``; else empty.
    """
    path = Path(path)
    out = FileSummary(path=path)
    schemas: dict[int, Schema] = {}
    msgs: list = []
    for rec in scan_records(path):
        if isinstance(rec, Header):
            out.library = rec.library
        elif isinstance(rec, Schema):
            schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            out.channels[rec.id] = _channel(rec, schemas)
        elif isinstance(rec, Message):
            if rec.channel_id not in out.channels:
                continue
            if out.message_count == 0:
                out.start_ns = out.end_ns = rec.log_time
            out.start_ns = min(out.start_ns, rec.log_time)
            out.end_ns = max(out.end_ns, rec.log_time)
            out.message_count += 1
            out.counts[rec.channel_id] = out.counts.get(rec.channel_id, 0) + 1
            if with_messages:
                msgs.append((rec.channel_id, rec.log_time, rec.publish_time, rec.sequence,
                             rec.data))
        elif isinstance(rec, Metadata):
            out.metadata[rec.name] = dict(rec.metadata)
    return out, msgs


def iter_messages(path: str | Path, topics: set[str] | None = None
                  ) -> Iterator[tuple[ChannelInfo, Message]]:
    """Yield (channel, message) of a complete file in log-time order, chunk CRCs checked.

    Raises
    ------
    BagError
        On a damaged chunk (named by index, byte offset, log-time range).
    """
    path = Path(path)
    try:
        with path.open('rb') as f:
            reader = SeekingReader(f, validate_crcs=True)
            summary = reader.get_summary()
            if summary is None:
                raise BagError(f"{path}: MCAP has no summary section - run 'orbit-gnc bag "
                               "recover'")
            chans = {cid: _channel(ch, summary.schemas) for cid, ch in summary.channels.items()}
            if summary.chunk_indexes:
                it = reader.iter_messages(topics=list(topics) if topics else None,
                                          log_time_order=True)
            else:
                # mcap 1.6 falls back to an unvalidated linear read here; do it validated.
                f.seek(0)
                it = NonSeekingReader(f, validate_crcs=True).iter_messages(
                    topics=list(topics) if topics else None, log_time_order=True)
            for _schema, channel, message in it:
                yield chans[channel.id], message
    except BagError:
        raise
    except (McapError, struct.error, ValueError, KeyError, EOFError, OSError) as exc:
        lines = locate_damage(path)
        if lines:
            raise corrupt_error(path, lines) from None
        raise BagError(f'{path}: corrupt MCAP ({type(exc).__name__}: {exc})') from None
    except Exception as exc:  # noqa: BLE001 - zstd/lz4 errors on damaged compressed bytes
        lines = locate_damage(path)
        if lines:
            raise corrupt_error(path, lines) from None
        raise BagError(f'{path}: corrupt MCAP ({type(exc).__name__}: {exc})') from None
