"""``orbit-gnc experiment geo`` end to end: report.md renders as markdown and its figures are there.

Runs the real experiment once (about 20 s, full horizons: a shorter one would leave the
per_km approach unreached and the report incomplete) and checks

* every table parses (markdown-it-py, commonmark + tables) with as many cells per row as
  its header, and the report has at least the tables it always writes;
* no Python repr leaks (``None``, ``['``, ``{'``);
* every claim row has exactly one verdict word, numbers and the model readings it rests on;
* every embedded image exists, has a caption and was written at >= 150 dpi; the figure set
  includes the kinds the paper lacks (attitude error, torque, wheel momentum, log range,
  per-axis force, delta-v).
"""
from __future__ import annotations

import argparse
import re
import struct
from pathlib import Path

import pytest

markdown_it = pytest.importorskip('markdown_it')

from orbit_gnc_core.experiments import geo  # noqa: E402
from orbit_gnc_core.experiments.geo_report import REPORT_TABLES  # noqa: E402
from orbit_gnc_core.experiments.markdown import VERDICTS  # noqa: E402

NEW_KINDS = ('fig14_range_log.png', 'fig15_attitude_error.png', 'fig16_euler_angles.png',
             'fig17_torque_axes.png', 'fig18_wheel_momentum.png', 'fig19_force_axes.png',
             'fig20_delta_v.png')
PAPER_FIGURES = 13
VERDICT_RE = re.compile(r'\b(' + '|'.join(sorted(map(re.escape, VERDICTS), key=len, reverse=True)) + r')\b')


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp('geo_report')
    parser = argparse.ArgumentParser()
    geo.add_arguments(parser)
    args = parser.parse_args(['--out', str(out), '--quiet'])
    assert geo.main(args) == 0
    text = (out / 'report.md').read_text(encoding='utf-8')
    md = markdown_it.MarkdownIt('commonmark').enable('table')
    return out, text, md.parse(text)


def _tables(tokens):
    """[[header cells], [row cells], ...] of every table, from the token stream."""
    tables, cur, row = [], None, None
    for t in tokens:
        if t.type == 'table_open':
            cur = []
        elif t.type == 'tr_open':
            row = []
        elif t.type == 'inline' and row is not None:
            row.append(t.content)
        elif t.type == 'tr_close':
            cur.append(row)
            row = None
        elif t.type == 'table_close':
            tables.append(cur)
            cur = None
    return tables


def _png_dpi(path: Path):
    """(width px, height px, dpi from pHYs or None) of a PNG."""
    data = path.read_bytes()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', path
    w, h = struct.unpack('>II', data[16:24])
    k = data.find(b'pHYs')
    if k < 0:
        return w, h, None
    ppu_x, ppu_y, unit = struct.unpack('>IIB', data[k + 4:k + 13])
    return w, h, ppu_x * 0.0254 if unit == 1 else None


def test_every_table_parses_with_its_declared_cells(run):
    out, text, tokens = run
    tables = _tables(tokens)
    assert len(tables) >= REPORT_TABLES
    # every table line of the source became a table row: nothing fell out of a table
    source_rows = sum(1 for line in text.splitlines() if line.startswith('|') and not re.match(r'^\|[ :\-|]+\|$', line))
    assert source_rows == sum(len(t) for t in tables)
    for t in tables:
        header = t[0]
        assert len(t) > 1, f'table {header} has no rows'
        for r in t[1:]:
            assert len(r) == len(header), (header, r)
            assert all(c.strip() for c in r[:1]), (header, r)


def test_no_python_reprs_and_human_units(run):
    _, text, _ = run
    for bad in ('None', "['", "{'", 'e+0', 'True', 'False'):
        assert bad not in text, bad
    assert not re.search(r'\b(nan|inf)\b', text)
    # GEO times in days, not 4.58e+05 s
    assert re.search(r'\b5\.3 d\b', text)


def test_every_claim_has_one_verdict_numbers_and_readings(run):
    _, _, tokens = run
    claim_tables = [t for t in _tables(tokens) if t[0][:2] == ['claim', 'verdict']]
    assert len(claim_tables) == 4          # per_m and per_km x paper and lever_arm coupling
    ids = set()
    for t in claim_tables:
        for claim, word, measured, rests in t[1:]:
            assert word in VERDICTS, word
            assert len(VERDICT_RE.findall(word)) == 1
            assert re.search(r'\d', measured), measured
            assert 'omega_RI' in rests and 'coupling' in rests and 'gains' in rests, rests
            ids.add(claim.split(':')[0])
    assert ids == {'C1', 'C2', 'C3', 'C4'}


def test_every_figure_embedded_with_caption_at_150_dpi(run):
    out, text, tokens = run
    inline = [t for t in tokens if t.type == 'inline']
    images = []     # (src, alt text, the next paragraph: its caption)
    for k, t in enumerate(inline):
        for c in t.children or []:
            if c.type == 'image':
                images.append((c.attrGet('src'), c.content, inline[k + 1] if k + 1 < len(inline) else None))
    files = {src for src, _, _ in images}
    assert len(images) == len(files) >= PAPER_FIGURES + len(NEW_KINDS)
    for src, alt, cap in images:
        assert alt.strip(), src
        assert cap is not None and [c.type for c in cap.children][:1] == ['em_open'], f'{src}: no caption'
        caption = ''.join(c.content for c in cap.children if c.type == 'text')
        assert caption == alt.replace('\\|', '|'), (src, caption, alt)
        w, h, dpi = _png_dpi(out / src)
        assert dpi is not None and dpi >= 149.5, (src, dpi)
        assert w >= 900 and h >= 450, (src, w, h)
    for k in range(1, PAPER_FIGURES + 1):
        assert any(f.startswith(f'fig{k:02d}_') for f in files), k
    assert set(NEW_KINDS) <= files
    # every PNG written is in the report
    assert {p.name for p in out.glob('*.png')} == files
