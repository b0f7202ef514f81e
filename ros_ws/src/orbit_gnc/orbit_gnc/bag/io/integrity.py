"""Integrity of one MCAP file: every CRC, and a record walk that survives a bad chunk.

MCAP protects a file with three kinds of CRC-32 (all optional, 0 = not written):

- each Chunk's ``uncompressed_crc`` (the decompressed records: messages, and
  the schemas and channels written inside chunks);
- the DataEnd record's ``data_section_crc`` (every byte before DataEnd:
  chunks, message indexes, metadata records such as the stored scenario);
- the Footer's ``summary_crc`` (summary section: channels, statistics, chunk
  and metadata indexes).

:func:`check_file_crcs` checks the last two without decoding anything (one
streaming pass, a ``zlib.crc32`` over the file); the readers check the first
as they decompress. :class:`FileWalk` reads the data section record by record
itself (mcap's public record classes and ``breakup_chunk``), checks every
chunk on its own and, where the summary can be trusted (footer present, summary
CRC valid), uses the summary's chunk index to step over a damaged record to the
next chunk. So a single flipped bit costs one chunk, never the rest of the
file, and every dropped chunk is named (index, byte offset, log-time range,
messages lost) by :class:`ChunkFault`.
"""
from __future__ import annotations

import bisect
import io
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import (
    Channel, Chunk, ChunkIndex, Footer, Header, Message, MessageIndex, Metadata, Schema,
    Statistics,
)
from mcap.stream_reader import CRCValidationError, breakup_chunk

MAGIC = b'\x89MCAP0\r\n'
_HEAD = 9                       # opcode (1) + record length (8)
_FOOTER = _HEAD + 8 + 8 + 4     # footer record
_DATA_END = _HEAD + 4           # data end record
_BLOCK = 1 << 20


def seconds(ns: int | None) -> str:
    """Nanoseconds as seconds with millisecond digits ('?' if unknown)."""
    return '?' if ns is None else f'{ns / 1e9:.3f}'


@dataclass
class ChunkFault:
    """A chunk (or other record range) whose content cannot be trusted.

    Attributes
    ----------
    index : int or None
        Chunk number in file order (0-based); None for a damaged non-chunk record.
    offset : int
        Byte offset of the record in the file.
    start_ns, end_ns : int or None
        Log-time range of its messages [ns] (from the trusted summary index if
        there is one, else from the chunk header), None if unknown.
    messages : int or None
        Messages lost (from the message index records after the chunk), None if unknown.
    reason : str
        What is wrong (CRC mismatch, cannot decompress, malformed record ...).
    """

    index: int | None
    offset: int
    start_ns: int | None
    end_ns: int | None
    messages: int | None
    reason: str

    def describe(self) -> str:
        """One line: ``chunk 3 at byte 41234 (log time a .. b s, 118 messages): reason``."""
        what = f'chunk {self.index}' if self.index is not None else 'record'
        lost = (f'{self.messages} messages' if self.messages is not None
                else 'message count unknown')
        times = (f'log time {seconds(self.start_ns)} .. {seconds(self.end_ns)} s'
                 if self.start_ns is not None else 'log time unknown')
        return f'{what} at byte {self.offset} ({times}, {lost}): {self.reason}'


def _reason(exc: Exception) -> str:
    if isinstance(exc, CRCValidationError):
        return (f'CRC mismatch (stored {exc.expected:#010x}, computed {exc.actual:#010x}); '
                'data corrupted')
    text = str(exc).splitlines()[0] if str(exc) else ''
    return f'unreadable ({type(exc).__name__}{": " + text if text else ""})'


def chunk_records(chunk: Chunk) -> list:
    """Decompress ``chunk`` and check its CRC; return its records.

    Raises
    ------
    Exception
        :class:`mcap.stream_reader.CRCValidationError` on a CRC mismatch, or
        whatever decompression / parsing raises on damaged bytes.
    """
    return breakup_chunk(chunk, validate_crc=True)


def read_footer(f, size: int) -> Footer | None:
    """The footer of an open file (``f`` binary, seekable), or None if it has none."""
    if size < len(MAGIC) * 2 + _FOOTER:
        return None
    f.seek(size - len(MAGIC) - _FOOTER)
    raw = f.read(_FOOTER + len(MAGIC))
    if len(raw) != _FOOTER + len(MAGIC) or raw[-len(MAGIC):] != MAGIC:
        return None
    opcode, length = struct.unpack_from('<BQ', raw)
    if opcode != Opcode.FOOTER or length != 20:
        return None
    start, offset_start, crc = struct.unpack_from('<QQI', raw, _HEAD)
    return Footer(summary_start=start, summary_offset_start=offset_start, summary_crc=crc)


def _crc_of_range(f, start: int, end: int) -> int:
    f.seek(start)
    crc, left = 0, end - start
    while left > 0:
        block = f.read(min(_BLOCK, left))
        if not block:
            break
        crc = zlib.crc32(block, crc)
        left -= len(block)
    return crc


def summary_crc_problem(f, size: int, footer: Footer) -> str | None:
    """None if the summary CRC matches (or is not written), else a one-line reason."""
    footer_pos = size - len(MAGIC) - _FOOTER
    start = footer.summary_start or footer_pos
    if not len(MAGIC) <= start <= footer_pos:
        return f'footer points to a summary at byte {footer.summary_start}, outside the file'
    if footer.summary_crc == 0:
        return None
    # The CRC covers the summary and the footer up to (excluding) its crc field.
    crc = _crc_of_range(f, start, footer_pos + _FOOTER - 4)
    if crc != footer.summary_crc:
        return (f'summary section CRC mismatch (bytes {start} .. {footer_pos}; stored '
                f'{footer.summary_crc:#010x}, computed {crc:#010x}): index/statistics corrupted')
    return None


def data_crc_problem(f, size: int, footer: Footer) -> str | None:
    """None if the data-section CRC matches (or is not written), else a one-line reason."""
    end = footer.summary_start or size - len(MAGIC) - _FOOTER
    pos = end - _DATA_END
    if pos < len(MAGIC):
        return None
    f.seek(pos)
    raw = f.read(_DATA_END)
    opcode, length, stored = struct.unpack('<BQI', raw)
    if opcode != Opcode.DATA_END or length != 4:
        return None   # not where this writer puts it: the record walk checks it
    if stored == 0:
        return None
    crc = _crc_of_range(f, 0, pos)
    if crc != stored:
        return (f'data section CRC mismatch (bytes 0 .. {pos}; stored {stored:#010x}, '
                f'computed {crc:#010x})')
    return None


def check_file_crcs(path: str | Path) -> list[str]:
    """Check the summary and data-section CRCs of a file with a footer; return problems."""
    path = Path(path)
    size = path.stat().st_size
    with path.open('rb') as f:
        footer = read_footer(f, size)
        if footer is None:
            return []
        problems = [p for p in (summary_crc_problem(f, size, footer),) if p]
        if not problems:
            problem = data_crc_problem(f, size, footer)
            if problem:
                problems.append(problem)
        return problems


def _parse(opcode: int, body: bytes):
    stream = ReadDataStream(io.BytesIO(body))
    if opcode == Opcode.HEADER:
        return Header.read(stream)
    if opcode == Opcode.SCHEMA:
        return Schema.read(stream)
    if opcode == Opcode.CHANNEL:
        return Channel.read(stream)
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    if opcode == Opcode.CHUNK:
        return Chunk.read(stream)
    if opcode == Opcode.MESSAGE_INDEX:
        return MessageIndex.read(stream)
    if opcode == Opcode.METADATA:
        return Metadata.read(stream)
    return None   # attachments, summary records ...: not needed here


_KNOWN = {int(op) for op in Opcode}


@dataclass
class FileWalk:
    """Read one file's data section record by record, checking every chunk.

    Iterate :meth:`records` (Header, Schema, Channel, Message, Metadata of
    intact chunks and records, in file order); afterwards the attributes say
    what was wrong.

    Attributes
    ----------
    faults : list of ChunkFault
        Damaged chunks/records that were skipped.
    tail : str or None
        Why the walk stopped before the end of the data section: a torn tail
        (killed writer) or damage that could not be stepped over.
    tail_offset : int or None
        Byte offset where that unreadable tail starts.
    footer : Footer or None
        The file's footer (None: no footer, e.g. killed writer).
    problems : list of str
        Summary / data-section CRC mismatches and index inconsistencies.
    chunks, unchecked_chunks : int
        Chunks seen, and how many of them carry no CRC.
    data_crc_checked : bool
        True when a data-section CRC was present and compared.
    """

    path: Path
    faults: list[ChunkFault] = field(default_factory=list)
    tail: str | None = None
    tail_offset: int | None = None
    footer: Footer | None = None
    problems: list[str] = field(default_factory=list)
    chunks: int = 0
    unchecked_chunks: int = 0
    data_crc_checked: bool = False
    summary_trusted: bool = False
    summary_schemas: dict[int, Schema] = field(default_factory=dict)
    summary_channels: dict[int, Channel] = field(default_factory=dict)
    summary_statistics: Statistics | None = None
    reached_data_end: bool = False
    size: int = 0

    def __post_init__(self) -> None:
        self.path = Path(self.path)
        self._index: dict[int, ChunkIndex] = {}
        self._offsets: list[int] = []

    # -- summary -------------------------------------------------------------
    def _load_summary(self, f) -> None:
        self.footer = read_footer(f, self.size)
        if self.footer is None:
            return
        problem = summary_crc_problem(f, self.size, self.footer)
        if problem:
            self.problems.append(problem)
            return
        if self.footer.summary_start == 0:
            return
        try:
            f.seek(0)
            summary = SeekingReader(f, validate_crcs=True).get_summary()
        except Exception as exc:  # noqa: BLE001 - a damaged summary is just untrusted
            self.problems.append(f'summary section unreadable ({_reason(exc)})')
            return
        if summary is None:
            return
        self.summary_trusted = True
        self.summary_schemas = dict(summary.schemas)
        self.summary_channels = dict(summary.channels)
        self.summary_statistics = summary.statistics
        for ci in summary.chunk_indexes:
            self._index[ci.chunk_start_offset] = ci
        self._offsets = sorted(self._index)

    def _next_chunk_after(self, pos: int) -> int | None:
        i = bisect.bisect_right(self._offsets, pos)
        return self._offsets[i] if i < len(self._offsets) else None

    def _chunk_number(self, pos: int) -> int | None:
        i = bisect.bisect_left(self._offsets, pos)
        if i < len(self._offsets) and self._offsets[i] == pos:
            return i
        return None

    # -- walk ----------------------------------------------------------------
    def records(self) -> Iterator[object]:
        """Yield the intact records of the data section in file order."""
        self.size = self.path.stat().st_size
        with self.path.open('rb') as f:
            self._load_summary(f)
            f.seek(0)
            if f.read(len(MAGIC)) != MAGIC:
                self.tail, self.tail_offset = 'bad magic', 0
                return
            crc = zlib.crc32(MAGIC)
            crc_ok = True          # False once bytes were skipped: the data CRC is moot
            pos = len(MAGIC)
            pending: ChunkFault | None = None   # its message indexes follow it
            n_chunk = 0
            while True:
                if pos != f.tell():
                    f.seek(pos)
                head = f.read(_HEAD)
                if len(head) < _HEAD:
                    self._stop(pos, 'file ends inside a record header (torn tail)')
                    return
                opcode, length = struct.unpack('<BQ', head)
                end = pos + _HEAD + length
                bad = None
                if opcode not in _KNOWN and opcode < 0x80:
                    bad = f'unknown record opcode {opcode:#04x}'
                elif end > self.size:
                    bad = (f'record of {length} bytes runs past the end of the file '
                           f'({self.size} bytes)')
                else:
                    nxt = self._next_chunk_after(pos)
                    if nxt is not None and nxt < end:
                        bad = f'record length {length} overruns the chunk at byte {nxt}'
                    ci = self._index.get(pos)
                    if ci is not None and (opcode != Opcode.CHUNK or ci.chunk_length != end - pos):
                        bad = 'chunk record header damaged (opcode/length differ from the index)'
                if bad is not None:
                    torn = end > self.size or (opcode == 0 and self._zeros_from(f, pos))
                    if not self._resync(f, pos, bad, torn):
                        return
                    pending = None
                    crc_ok = False
                    pos = self._next_chunk_after(pos)
                    n_chunk = self._chunk_number(pos)
                    continue
                body = f.read(length)
                if opcode == Opcode.DATA_END:
                    stored = struct.unpack('<I', body[:4])[0] if len(body) >= 4 else 0
                    self.reached_data_end = True
                    if stored and crc_ok:
                        self.data_crc_checked = True
                        # A damaged chunk explains a mismatch; without one the damage is
                        # in bytes no chunk CRC covers.
                        if stored != crc and not self.faults:
                            self.problems.append(
                                f'data section CRC mismatch (bytes 0 .. {pos}; stored '
                                f'{stored:#010x}, computed {crc:#010x}) with every chunk '
                                'intact: a metadata record, message index or chunk header '
                                'is damaged')
                    return
                crc = zlib.crc32(head, crc)
                crc = zlib.crc32(body, crc)
                if opcode == Opcode.FOOTER:
                    self.reached_data_end = True
                    return
                try:
                    rec = _parse(opcode, body)
                except Exception as exc:  # noqa: BLE001
                    if opcode == Opcode.CHUNK:
                        rec = None
                        fault = self._fault(pos, n_chunk, None, _reason(exc))
                        self.faults.append(fault)
                        pending = fault
                        n_chunk += 1
                        self.chunks += 1
                        pos = end
                        continue
                    if opcode == Opcode.MESSAGE_INDEX:
                        pos = end      # an index is only a count; the chunk is checked itself
                        continue
                    self.faults.append(ChunkFault(None, pos, None, None, None,
                                                  f'{Opcode(opcode).name} {_reason(exc)}'))
                    pos = end
                    continue
                pos = end
                if isinstance(rec, Chunk):
                    self.chunks += 1
                    if rec.uncompressed_crc == 0:
                        self.unchecked_chunks += 1
                    try:
                        inner = chunk_records(rec)
                    except Exception as exc:  # noqa: BLE001
                        fault = self._fault(pos - _HEAD - length, n_chunk, rec, _reason(exc))
                        self.faults.append(fault)
                        pending = fault
                        n_chunk += 1
                        continue
                    pending = None
                    n_chunk += 1
                    yield from inner
                elif isinstance(rec, MessageIndex):
                    if pending is not None:
                        pending.messages = (pending.messages or 0) + len(rec.records)
                elif rec is not None:
                    pending = None
                    yield rec

    def _fault(self, pos: int, number: int, chunk: Chunk | None, reason: str) -> ChunkFault:
        ci = self._index.get(pos)
        if ci is not None:
            return ChunkFault(self._chunk_number(pos), pos, ci.message_start_time,
                              ci.message_end_time, None, reason)
        if chunk is not None:
            return ChunkFault(number, pos, chunk.message_start_time, chunk.message_end_time,
                              None, reason)
        return ChunkFault(number, pos, None, None, None, reason)

    def _zeros_from(self, f, pos: int) -> bool:
        """True if every byte from ``pos`` to the end is zero (a zero-filled torn tail)."""
        f.seek(pos)
        while True:
            block = f.read(_BLOCK)
            if not block:
                return True
            if block.count(0) != len(block):
                return False

    def _indexed_count(self, f, ci: ChunkIndex) -> int | None:
        """Messages of an indexed chunk, from its message index records (None if unreadable)."""
        total = 0
        try:
            for off in ci.message_index_offsets.values():
                f.seek(off)
                opcode, length = struct.unpack('<BQ', f.read(_HEAD))
                if opcode != Opcode.MESSAGE_INDEX or off + _HEAD + length > self.size:
                    return None
                total += len(MessageIndex.read(ReadDataStream(io.BytesIO(f.read(length)))).records)
        except Exception:  # noqa: BLE001
            return None
        return total

    def _resync(self, f, pos: int, why: str, torn: bool) -> bool:
        """Record damage at ``pos``; True if the walk can go on at the next indexed chunk."""
        nxt = self._next_chunk_after(pos)
        if nxt is None:
            self._stop(pos, f'{why} (torn tail)' if torn and self.footer is None else why)
            return False
        number = self._chunk_number(pos)
        ci = self._index.get(pos)
        if ci is not None:
            self.chunks += 1
            self.faults.append(ChunkFault(number, pos, ci.message_start_time,
                                          ci.message_end_time, self._indexed_count(f, ci), why))
        else:
            self.faults.append(ChunkFault(None, pos, None, None, None,
                                          f'{why}; skipped {nxt - pos} bytes to the next chunk'))
        return True

    def _stop(self, pos: int, why: str) -> None:
        self.tail, self.tail_offset = why, pos

    # -- verdict -------------------------------------------------------------
    @property
    def torn(self) -> bool:
        """True when the file simply ends early (killed writer), with no other damage."""
        return self.footer is None and self.tail is not None and 'torn tail' in self.tail

    @property
    def intact(self) -> bool:
        """Footer present, every chunk and CRC fine, data section read to its end."""
        return (self.footer is not None and not self.faults and not self.problems
                and self.tail is None and self.reached_data_end)

    def damage(self) -> list[str]:
        """One line per fault, problem and (non-torn) unreadable tail."""
        lines = [f.describe() for f in self.faults] + list(self.problems)
        if self.tail is not None and not self.torn:
            lines.append(f'unreadable from byte {self.tail_offset} to the end '
                         f'({self.size - (self.tail_offset or 0)} bytes): {self.tail}')
        return lines
