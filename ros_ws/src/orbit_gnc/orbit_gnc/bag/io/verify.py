"""``orbit-gnc bag verify``: is every byte intact and every step recorded?

Two checks over every file of a bag:

1. **Integrity**: every chunk CRC, the data-section CRC and the summary CRC
   (:class:`orbit_gnc.bag.io.integrity.FileWalk`), summary statistics against
   the messages actually read, and metadata.yaml readable.
2. **Completeness**: the header stamps of every per-step topic against the
   plant's step grid t_k = k*dt. The plant publishes its states for
   k = 0..N (N+1 stamps: ``PLANT_TOPICS``); the controllers answer
   k = 0..N-1 (``CONTROL_TOPICS``; an answer to t_N may or may not be there).
   A resent state (same stamp twice) is fine and counted; a missing stamp is
   a gap. N and dt come from the plant's last ``/diagnostics`` status
   (``step``, and ``dt_s`` / ``n_steps`` where the plant reports them, else
   dt = ``t_s`` / ``step``), else from the scenario stored in the bag
   (``simulation.control_dt_s`` or ``dt_s``, ``simulation.duration_s``), else
   from the ``/orbit/relative_state`` stamps themselves (median spacing,
   last stamp). If states run past the reported N (a stale last report), N is
   the last state's step. A formation records each member's topics under
   its namespace (``/sat1/orbit/relative_state``, ``/sat1/orbit/thrust_cmd``
   ...; one ``/clock``): those are checked against the same grid. Other
   topics (``/diagnostics``, ``/rosout``, ``/parameter_events`` ...) are
   listed, not checked.

Exit status of the command (:attr:`VerifyReport.exit_code`): 0 complete,
3 readable but incomplete (gaps, torn tail of a killed recorder; every CRC
valid), 1 corrupt or unreadable (CRC mismatch, damaged record, bad
metadata.yaml), 2 bad argument (handled by the command line).
"""
from __future__ import annotations

import functools
import re
import statistics
import struct
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema

from orbit_gnc.bag.io.bag_files import resolve_files
from orbit_gnc.bag.io.errors import BagError
from orbit_gnc.bag.io.integrity import FileWalk
from orbit_gnc.bag.io.mcap_file_reader import check_start

PLANT_TOPICS = ('/orbit/relative_state', '/orbit/reference_eci', '/orbit/chaser_eci',
                '/orbit/attitude', '/orbit/disturbance_accel', '/clock')
CONTROL_TOPICS = ('/orbit/thrust_cmd', '/orbit/torque_cmd')
STATE_TOPIC = '/orbit/relative_state'
DIAGNOSTICS_TOPIC = '/diagnostics'
PLANT_STATUS = 'orbit_sim_node: plant'
SCENARIO_RECORD = 'orbit_gnc_scenario'
MAX_GAP_LINES = 10          # per topic; the rest is summed up in one line

EXIT_COMPLETE, EXIT_CORRUPT, EXIT_INCOMPLETE = 0, 1, 3
# The plant's ``run_state`` in its last report: only these say how many steps the run had.
FINAL_RUN_STATES = ('complete', 'interrupted', 'failed')   # failed: a plant state failed
# A formation member's ``/orbit/...`` topic under its namespace: ``/sat1/orbit/thrust_cmd``.
_MEMBER_TOPIC = re.compile(r'^(?:/[A-Za-z_][A-Za-z0-9_]*)+(/orbit/[A-Za-z0-9_]+)$')


@functools.lru_cache(maxsize=None)
def _base(topic: str) -> str:
    """``topic`` without a formation member's namespace (``/sat1/orbit/x`` -> ``/orbit/x``)."""
    match = _MEMBER_TOPIC.match(topic)
    return match.group(1) if match else topic


def _kind(topic: str) -> str:
    """``plant``, ``control`` (per-step topics, namespaced or not) or ``other``."""
    base = _base(topic)
    return 'plant' if base in PLANT_TOPICS else 'control' if base in CONTROL_TOPICS else 'other'


def _stamp_ns(data: bytes) -> int | None:
    """Header stamp (or rosgraph_msgs/Clock ``clock``) of a CDR message [ns], None if too short.

    Every per-step type starts with a builtin_interfaces/Time right after the
    4-byte encapsulation header: int32 sec, uint32 nanosec.
    """
    if len(data) < 12 or data[0] != 0 or data[1] not in (0, 1):
        return None
    sec, nsec = struct.unpack_from('<iI' if data[1] == 1 else '>iI', data, 4)
    return sec * 1_000_000_000 + nsec


def _t(k: int, dt_ns: int) -> str:
    return f'{k * dt_ns / 1e9:.12g}'


@dataclass
class TopicCheck:
    """What :func:`verify_bag` found for one topic.

    Attributes
    ----------
    kind : str
        ``plant`` (k = 0..N), ``control`` (k = 0..N-1, k = N optional) or
        ``other`` (not checked).
    count : int
        Messages read.
    stamps : int
        Distinct on-grid steps present.
    duplicates : int
        Messages repeating a stamp already seen (resends; fine).
    missing : list of (int, int)
        Runs of missing steps, inclusive (k_first, k_last).
    off_grid, beyond, unreadable : int
        Stamps not on t_k = k*dt, stamps past the expected range, messages
        too short to hold a stamp.
    answers_final : bool
        Control topics: the answer to t_N is present.
    """

    topic: str
    type_name: str
    kind: str
    count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    stamps: int = 0
    duplicates: int = 0
    missing: list[tuple[int, int]] = field(default_factory=list)
    off_grid: int = 0
    beyond: int = 0
    unreadable: int = 0
    answers_final: bool = False

    @property
    def missing_count(self) -> int:
        """Missing steps in all gaps."""
        return sum(b - a + 1 for a, b in self.missing)


@dataclass
class VerifyReport:
    """Result of :func:`verify_bag`.

    Attributes
    ----------
    complete : bool
        Every CRC valid, nothing damaged, no gap.
    corrupt : bool
        Some byte cannot be trusted (CRC mismatch, damaged record, bad
        metadata.yaml, statistics that disagree with the data).
    lines : list of str
        One line per problem: damaged chunk, gap, torn tail ...
    topics : list of TopicCheck
        Every topic of the bag, per-step ones checked.
    notes : list of str
        Remarks that do not make the bag incomplete.
    n_steps, dt_s : int or None, float or None
        The step grid used; ``grid_source`` says where it came from.
    """

    path: Path
    complete: bool = False
    corrupt: bool = False
    lines: list[str] = field(default_factory=list)
    topics: list[TopicCheck] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    n_steps: int | None = None
    dt_s: float | None = None
    grid_source: str = ''
    files: int = 0
    messages: int = 0
    chunks: int = 0
    crc_kinds: list[str] = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        """0 complete, 1 corrupt, 3 readable but incomplete."""
        if self.corrupt:
            return EXIT_CORRUPT
        return EXIT_COMPLETE if self.complete else EXIT_INCOMPLETE

    def format(self) -> str:
        """Verdict line, one line per problem, one summary line per topic, notes."""
        verdict = 'complete' if self.complete else 'CORRUPT' if self.corrupt else 'INCOMPLETE'
        grid = (f'{self.n_steps} steps of {self.dt_s:g} s ({self.grid_source})'
                if self.n_steps is not None and self.dt_s else 'no step grid (no per-step topic)')
        crcs = ', '.join(self.crc_kinds) if self.crc_kinds else 'none present'
        out = [f'{self.path}: {verdict}: {grid}; {self.files} file(s), {self.messages} messages, '
               f'{self.chunks} chunks; CRCs checked: {crcs}']
        out += self.lines
        width = max((len(t.topic) for t in self.topics), default=0)
        dt_ns = int(round(self.dt_s * 1e9)) if self.dt_s else 0
        for t in self.topics:
            if t.kind == 'other' or not dt_ns:
                out.append(f'  {t.topic:<{width}}  {t.count} messages (not per-step, not checked)')
                continue
            rng = (f't = {t.first_ns / 1e9:.12g} .. {t.last_ns / 1e9:.12g} s'
                   if t.first_ns is not None else 'no stamps')
            extra = []
            if t.duplicates:
                extra.append(f'{t.duplicates} duplicate')
            if t.kind == 'control':
                extra.append('answer to t_N ' + ('present' if t.answers_final else 'absent'))
            if t.missing:
                extra.append(f'{t.missing_count} missing')
            tail = f' ({", ".join(extra)})' if extra else ''
            out.append(f'  {t.topic:<{width}}  {t.count} messages, {t.stamps} stamps, {rng}{tail}')
        out += [f'  note: {n}' for n in self.notes]
        return '\n'.join(out)


def _plant_status(diag_msgs: list[tuple[int, bytes, str]]) -> dict[str, str] | None:
    """Key/values of the plant's last /diagnostics status (by log time)."""
    from orbit_gnc.bag.io.decode import decode
    for _log, data, type_name in sorted(diag_msgs, key=lambda m: m[0], reverse=True):
        try:
            msg = decode(data, type_name)
        except BagError:
            continue
        for status in getattr(msg, 'status', []):
            if status.name == PLANT_STATUS:
                return {kv.key: kv.value for kv in status.values}
    return None


def _grid_from_diagnostics(values: dict[str, str], notes: list[str]
                           ) -> tuple[int | None, float | None]:
    try:
        step = int(values['step'])
    except (KeyError, ValueError):
        return None, None
    dt = None
    try:
        if 'dt_s' in values:
            dt = float(values['dt_s'])
        elif 't_s' in values and step > 0:
            dt = float(values['t_s']) / step
    except ValueError:
        dt = None
    if 'n_steps' in values:
        try:
            planned = int(values['n_steps'])
            if step < planned:
                notes.append(f'the plant stopped at step {step} of {planned} planned')
        except ValueError:
            pass
    return step, dt if dt and dt > 0 else None


def _grid_from_scenario(record: dict[str, str] | None, path: Path
                        ) -> tuple[int | None, float | None]:
    if not record or not record.get('yaml'):
        return None, None
    from orbit_gnc.bag.io.bag_reader import Bag
    from orbit_gnc.bag.io.bag_scenario import scenario_of
    from orbit_gnc.bag.io.mcap_file_reader import FileSummary
    try:
        sc = scenario_of(Bag(path, [FileSummary(path=path, metadata={SCENARIO_RECORD: record})]))
    except BagError:
        return None, None
    sim = sc.get('simulation', {}) if isinstance(sc, dict) else {}
    dt = sim.get('control_dt_s', sim.get('dt_s'))
    duration = sim.get('duration_s')
    try:
        dt = float(dt) if dt is not None else None
        n = int(round(float(duration) / dt)) if duration is not None and dt else None
    except (TypeError, ValueError, ZeroDivisionError):
        return None, None
    return n, dt if dt and dt > 0 else None


def _check_topic(t: TopicCheck, stamps: list[int], n: int, dt_ns: int) -> None:
    tol = max(1000, dt_ns // 1_000_000)        # 1 us, or a millionth of a step
    seen: set[int] = set()
    for ns in stamps:
        k = round(ns / dt_ns)
        if k < 0 or abs(ns - k * dt_ns) > tol:
            t.off_grid += 1
            continue
        if k in seen:
            t.duplicates += 1
            continue
        seen.add(k)
        if k > n:
            t.beyond += 1
    last = n if t.kind == 'plant' else n - 1
    t.answers_final = n in seen
    t.stamps = len(seen)
    k, run = 0, None
    while k <= last:
        if k not in seen:
            run = (k, k) if run is None else (run[0], k)
        elif run is not None:
            t.missing.append(run)
            run = None
        k += 1
    if run is not None:
        t.missing.append(run)


def _gap_lines(t: TopicCheck, dt_ns: int) -> list[str]:
    lines = []
    for a, b in t.missing[:MAX_GAP_LINES]:
        n = b - a + 1
        span = f't = {_t(a, dt_ns)} s' if n == 1 else f't = {_t(a, dt_ns)} .. {_t(b, dt_ns)} s'
        lines.append(f'{t.topic}: missing {n} stamp{"s" if n > 1 else ""}, {span}')
    rest = t.missing[MAX_GAP_LINES:]
    if rest:
        lines.append(f'{t.topic}: ... and {len(rest)} more gaps '
                     f'({sum(b - a + 1 for a, b in rest)} stamps)')
    if t.off_grid:
        lines.append(f'{t.topic}: {t.off_grid} stamps off the t_k = k*{dt_ns / 1e9:g} s grid')
    if t.unreadable:
        lines.append(f'{t.topic}: {t.unreadable} messages too short to hold a stamp')
    return lines


def verify_bag(path: str | Path) -> VerifyReport:
    """Check every CRC and every per-step topic of a bag folder or ``.mcap`` file.

    Raises
    ------
    BagError
        If ``path`` does not exist, holds no ``.mcap`` file, or a file is not
        MCAP at all (empty, bad magic); everything else is in the report.
    """
    rep = VerifyReport(Path(path))
    files, warnings = resolve_files(path)
    if warnings:
        rep.corrupt = True
        rep.lines += warnings
    channels: dict[tuple[int, int], tuple[str, str]] = {}   # (file, channel id) -> topic, type
    topic_types: dict[str, str] = {}
    stamps: dict[str, list[int]] = {}
    counts: dict[str, int] = {}
    unreadable: dict[str, int] = {}
    diag: list[tuple[int, bytes, str]] = []
    scenario: dict[str, str] | None = None
    any_data_crc = any_summary_crc = any_chunk_crc = False
    for fi, fpath in enumerate(files):
        check_start(fpath)
        rep.files += 1
        walk = FileWalk(fpath)
        schemas: dict[int, Schema] = {}
        read_counts: dict[int, int] = {}

        def channel_of(cid: int, fi=fi, walk=walk, schemas=schemas):
            key = (fi, cid)
            if key not in channels:
                ch = walk.summary_channels.get(cid)
                if ch is None:
                    return None
                _add_channel(ch, fi, schemas or walk.summary_schemas)
            return channels[key]

        def _add_channel(ch: Channel, fi: int, schemas: dict[int, Schema]) -> None:
            schema = schemas.get(ch.schema_id) or walk.summary_schemas.get(ch.schema_id)
            type_name = schema.name if schema else ''
            channels[(fi, ch.id)] = (ch.topic, type_name)
            topic_types.setdefault(ch.topic, type_name)
            counts.setdefault(ch.topic, 0)

        for rec in walk.records():
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                _add_channel(rec, fi, schemas)
            elif isinstance(rec, Message):
                info = channel_of(rec.channel_id)
                if info is None:
                    continue
                topic, type_name = info
                rep.messages += 1
                counts[topic] += 1
                read_counts[rec.channel_id] = read_counts.get(rec.channel_id, 0) + 1
                if _kind(topic) != 'other':
                    ns = _stamp_ns(rec.data)
                    if ns is None:
                        unreadable[topic] = unreadable.get(topic, 0) + 1
                    else:
                        stamps.setdefault(topic, []).append(ns)
                elif topic == DIAGNOSTICS_TOPIC:
                    diag.append((rec.log_time, rec.data, type_name))
            elif isinstance(rec, Metadata) and rec.name == SCENARIO_RECORD and scenario is None:
                scenario = dict(rec.metadata)
        for ch in walk.summary_channels.values():   # channels with no message read
            channel_of(ch.id)
        rep.chunks += walk.chunks
        damage = walk.damage()
        if damage:
            rep.corrupt = True
            rep.lines += [f'{fpath.name}: {line}' for line in damage]
        if walk.torn:
            rep.lines.append(
                f'{fpath.name}: no summary/footer (recorder killed?): read up to byte '
                f'{walk.tail_offset}, {walk.size - (walk.tail_offset or 0)} bytes of torn tail '
                "lost - run 'orbit-gnc bag recover'")
        elif walk.footer is None and not damage:
            rep.lines.append(f"{fpath.name}: no footer (file cut short) - run 'orbit-gnc bag "
                             "recover'")
        stats = walk.summary_statistics
        if stats is not None and not walk.faults and walk.tail is None:
            wrong = [cid for cid, n in stats.channel_message_counts.items()
                     if read_counts.get(cid, 0) != n]
            if wrong:
                rep.corrupt = True
                rep.lines.append(f'{fpath.name}: summary statistics disagree with the messages '
                                 f'read on {len(wrong)} channel(s)')
        any_data_crc |= walk.data_crc_checked
        any_summary_crc |= bool(walk.footer and walk.footer.summary_crc)
        any_chunk_crc |= walk.chunks > walk.unchecked_chunks
        if walk.unchecked_chunks:
            rep.notes.append(f'{fpath.name}: {walk.unchecked_chunks} of {walk.chunks} chunks '
                             'carry no CRC (not checkable)')
        if walk.footer is not None and walk.reached_data_end and not walk.data_crc_checked \
                and not damage:
            rep.notes.append(f'{fpath.name}: no data-section CRC written (older recorder): '
                             'metadata records and message indexes unchecked')
    rep.crc_kinds = [name for name, ok in (('chunks', any_chunk_crc),
                                           ('data section', any_data_crc),
                                           ('summary', any_summary_crc)) if ok]
    _check_steps(rep, stamps, counts, topic_types, unreadable, diag, scenario)
    rep.complete = not rep.corrupt and not rep.lines
    return rep


def _check_steps(rep: VerifyReport, stamps: dict[str, list[int]], counts: dict[str, int],
                 topic_types: dict[str, str], unreadable: dict[str, int],
                 diag: list, scenario: dict[str, str] | None) -> None:
    n, dt = None, None
    values = _plant_status(diag) if diag else None
    if values is not None:
        n, dt = _grid_from_diagnostics(values, rep.notes)
        rep.grid_source = "the plant's last /diagnostics"
        if n is not None and values.get('run_state') not in FINAL_RUN_STATES:
            # Not the plant's final report (the record stops early: a killed recorder, a cut
            # file): what it planned is the reference, not how far it had got.
            planned = [n] + [int(values['n_steps'])] * values.get('n_steps', '').isdigit()
            sn, _ = _grid_from_scenario(scenario, rep.path)
            n_ref = max(planned + ([sn] if sn is not None else []))
            if n_ref > n:
                rep.notes.append(f"the bag has no final plant report (last: step {n}); checked "
                                 f'against the {n_ref} planned steps')
                n = n_ref
    if n is None or dt is None:
        sn, sdt = _grid_from_scenario(scenario, rep.path)
        if n is None and sn is not None:
            n, rep.grid_source = sn, 'the scenario stored in the bag'
        if dt is None and sdt is not None:
            dt = sdt
            if values is None:
                rep.grid_source = 'the scenario stored in the bag'
    state_topics = [t for t in sorted(counts) if _base(t) == STATE_TOPIC and counts[t]]
    state = sorted(set(stamps.get(state_topics[0], []))) if state_topics else []
    if dt is None and len(state) >= 2:
        dt = statistics.median(b - a for a, b in zip(state, state[1:])) / 1e9
        rep.grid_source = f'the median {state_topics[0]} stamp spacing'
    per_step = [t for t in sorted(counts) if _kind(t) != 'other']
    if not state_topics:
        rep.lines.append(f'no {STATE_TOPIC} message: nothing of the run was recorded')
    if dt is None or dt <= 0:
        rep.topics = [TopicCheck(t, topic_types.get(t, ''), 'other', counts[t])
                      for t in sorted(counts)]
        if per_step:
            rep.lines.append('no step grid: no plant /diagnostics, no scenario record and '
                             f'fewer than two {STATE_TOPIC} stamps')
        return
    dt_ns = int(round(dt * 1e9))
    # States past the reported N: the last report was stale (killed run).
    last_state_k = max((round(ns / dt_ns) for t in stamps if _kind(t) == 'plant'
                        for ns in stamps[t]), default=None)
    if n is None:
        n = last_state_k if last_state_k is not None else 0
        rep.grid_source = rep.grid_source or f'the last {STATE_TOPIC} stamp'
        if rep.grid_source.startswith('the median'):
            rep.grid_source += f' and the last {STATE_TOPIC} stamp'
    elif last_state_k is not None and last_state_k > n:
        rep.notes.append(f'states run to step {last_state_k}, past N = {n} from '
                         f'{rep.grid_source} (stale report); checked up to {last_state_k}')
        n = last_state_k
    rep.n_steps, rep.dt_s = n, dt_ns / 1e9
    for topic in sorted(counts):
        kind = _kind(topic)
        t = TopicCheck(topic, topic_types.get(topic, ''), kind, counts[topic])
        rep.topics.append(t)
        if kind == 'other':
            continue
        s = stamps.get(topic, [])
        t.unreadable = unreadable.get(topic, 0)
        if s:
            t.first_ns, t.last_ns = min(s), max(s)
        _check_topic(t, s, n, dt_ns)
        rep.lines += _gap_lines(t, dt_ns)
        if t.beyond:
            rep.notes.append(f'{topic}: {t.beyond} stamps past t_N = {_t(n, dt_ns)} s')
