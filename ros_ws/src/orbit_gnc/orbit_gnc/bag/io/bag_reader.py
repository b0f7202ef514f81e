"""Open a recorded bag (folder or file) for the analysis and replay tools.

Every failure becomes a one-line :class:`BagError`. A bag whose recorder
was killed is refused with a hint to run ``orbit-gnc bag recover`` unless
``allow_partial`` is set, in which case it is read up to its last complete
chunk.
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from orbit_gnc.bag.io.bag_files import resolve_files
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.mcap_file_reader import (
    ChannelInfo, FileSummary, iter_messages, read_summary, scan_file,
)


@dataclass
class TopicSummary:
    """A topic aggregated over all files of a bag."""

    name: str
    type_name: str
    encoding: str
    qos_text: str
    type_hash: str
    count: int = 0
    channel: ChannelInfo | None = None


@dataclass
class BagMessage:
    """One recorded message: raw CDR bytes and its times [ns]."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


@dataclass
class Bag:
    """A readable bag.

    Attributes
    ----------
    path : Path
        What was opened.
    files : list of FileSummary
        One per storage file, in split order.
    partial : bool
        True when at least one file was scanned (no valid summary).
    warnings : list of str
        One-line notes for the user (e.g. an unusable metadata.yaml that was
        bypassed); the command line prints them on stderr.
    """

    path: Path
    files: list[FileSummary] = field(default_factory=list)
    partial: bool = False
    warnings: list[str] = field(default_factory=list)

    @property
    def topics(self) -> dict[str, TopicSummary]:
        """Topic name -> summary, counts summed over files."""
        out: dict[str, TopicSummary] = {}
        for fs in self.files:
            for cid, ch in fs.channels.items():
                t = out.get(ch.topic)
                if t is None:
                    t = out[ch.topic] = TopicSummary(
                        ch.topic, ch.type_name, ch.encoding,
                        ch.metadata.get('offered_qos_profiles', ''),
                        ch.metadata.get('topic_type_hash', ''), 0, ch)
                t.count += fs.counts.get(cid, 0)
        return out

    @property
    def message_count(self) -> int:
        """Total messages."""
        return sum(f.message_count for f in self.files)

    @property
    def start_ns(self) -> int:
        """Earliest log time [ns] (0 if empty)."""
        return min((f.start_ns for f in self.files if f.message_count), default=0)

    @property
    def end_ns(self) -> int:
        """Latest log time [ns] (0 if empty)."""
        return max((f.end_ns for f in self.files if f.message_count), default=0)

    def metadata_record(self, name: str) -> dict[str, str] | None:
        """The first file's MCAP metadata record ``name`` (e.g. ``orbit_gnc_scenario``)."""
        for fs in self.files:
            if name in fs.metadata:
                return fs.metadata[name]
        return None

    def messages(self, topics: set[str] | None = None) -> Iterator[BagMessage]:
        """Yield messages of all files in log-time order (files are consecutive)."""
        for fs in self.files:
            if fs.complete:
                for ch, msg in iter_messages(fs.path, topics):
                    yield BagMessage(ch.topic, ch.type_name, msg.log_time, msg.publish_time,
                                     msg.data)
            else:
                _, msgs = scan_file(fs.path, with_messages=True)
                rows = [(m[1], i, m) for i, m in enumerate(msgs)
                        if fs.channels.get(m[0]) and
                        (not topics or fs.channels[m[0]].topic in topics)]
                heapq.heapify(rows)
                while rows:
                    _, _, (cid, log_t, pub_t, _seq, data) = heapq.heappop(rows)
                    ch = fs.channels[cid]
                    yield BagMessage(ch.topic, ch.type_name, log_t, pub_t, data)


def open_bag(path: str | Path, allow_partial: bool = False) -> Bag:
    """Open a bag folder or ``.mcap`` file.

    Parameters
    ----------
    path : str or Path
        rosbag2 folder or single ``.mcap`` file.
    allow_partial : bool
        Scan files with no summary (killed recorder) instead of refusing them.

    Raises
    ------
    BagError
        Missing, empty, non-MCAP, wrong-profile, truncated (unless
        ``allow_partial``) or corrupt input (any CRC mismatch: summary, data
        section, or a chunk when :meth:`Bag.messages` reaches it).
    """
    files, warnings = resolve_files(path)
    bag = Bag(Path(path), warnings=warnings)
    for fpath in files:
        try:
            bag.files.append(read_summary(fpath))
        except BagError as exc:
            if not allow_partial or 'truncated' not in str(exc) and 'no summary' not in str(exc):
                raise
            summary, _ = scan_file(fpath)
            bag.files.append(summary)
            bag.partial = True
    return bag
