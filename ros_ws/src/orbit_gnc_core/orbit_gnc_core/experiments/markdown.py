"""Markdown for the experiment reports: tables a GFM parser renders, numbers in human units.

Every ``report.md`` table goes through :func:`table` (pipes inside cells escaped,
one cell per column, checked) and every number through the formatters below, so no
Python repr (``None``, ``[...]``, ``{...}``) reaches the text.

>>> print(table(['run', 'peak |F| [N]'], [['mpc', number(0.2)]]))
| run | peak \\|F\\| [N] |
| --- | ---: |
| mpc | 0.2 |
>>> duration(4.58e5), duration(3420.0), duration(None)
('5.3 d', '57 min', 'never')
>>> distance(12.3), distance(30421.0), speed(15.9731)
('12.3 m', '30.4 km', '15.97 m/s')
"""
from __future__ import annotations

import math

VERDICTS = ('holds', 'partly holds', 'does not hold', 'not tested')


def cell(value) -> str:
    """A table cell: text with ``|`` escaped and no line breaks."""
    return str(value).replace('\\', '\\\\').replace('|', '\\|').replace('\n', ' ')


def table(headers, rows, align=None) -> str:
    """A GFM table. ``align``: one of 'l', 'r', 'c' per column (default: first left, others right).

    Raises ``ValueError`` when a row has a different number of cells than ``headers``.
    """
    headers = list(headers)
    n = len(headers)
    align = list(align) if align is not None else ['l'] + ['r'] * (n - 1)
    if len(align) != n:
        raise ValueError(f'align has {len(align)} entries for {n} columns')
    rule = {'l': '---', 'r': '---:', 'c': ':---:'}
    lines = ['| ' + ' | '.join(cell(h) for h in headers) + ' |',
             '| ' + ' | '.join(rule[a] for a in align) + ' |']
    for k, row in enumerate(rows):
        row = list(row)
        if len(row) != n:
            raise ValueError(f'row {k} has {len(row)} cells for {n} columns: {row!r}')
        lines.append('| ' + ' | '.join(cell(c) for c in row) + ' |')
    return '\n'.join(lines)


def _missing(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v))


def number(v, digits: int = 3, unit: str = '') -> str:
    """``v`` to ``digits`` significant figures with thousands separators; '-' when missing."""
    if _missing(v):
        return '-'
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    v = float(v)
    if math.isinf(v):
        return ('+' if v > 0 else '-') + 'inf' + (f' {unit}' if unit else '')
    if v != 0 and (abs(v) >= 1e7 or abs(v) < 1e-3):
        text = f'{v:.{digits}g}'.replace('e+0', 'e').replace('e+', 'e').replace('e-0', 'e-')
    else:
        mag = int(math.floor(math.log10(abs(v)))) if v else 0
        decimals = max(0, digits - 1 - mag)
        text = f'{v:,.{decimals}f}'
        if '.' in text:   # 0.200 -> 0.2: trailing zeros claim a precision nobody measured
            text = text.rstrip('0').rstrip('.')
    return f'{text} {unit}' if unit else text


def duration(s, never: str = 'never') -> str:
    """A time span in the unit a person reads it in: s, min, h or d."""
    if _missing(s):
        return never
    s = float(s)
    if abs(s) < 120.0:
        return f'{s:.0f} s' if abs(s) >= 10 else f'{s:.3g} s'
    if abs(s) < 3 * 3600.0:
        return f'{s / 60.0:.0f} min'
    if abs(s) < 3 * 86400.0:
        return f'{s / 3600.0:.1f} h'
    return f'{s / 86400.0:.1f} d'


def distance(m) -> str:
    """A distance in m below 10 km, in km above."""
    if _missing(m):
        return '-'
    m = float(m)
    if abs(m) >= 1e4:
        return number(m / 1e3, 3, 'km')
    return number(m, 3, 'm')


def speed(m_s) -> str:
    """A velocity change [m/s] to two decimals (four significant figures below 1 m/s)."""
    if _missing(m_s):
        return '-'
    m_s = float(m_s)
    return f'{m_s:,.2f} m/s' if abs(m_s) >= 1 else number(m_s, 3, 'm/s')


def verdict(holds) -> str:
    """One verdict word for a claim: True, False, 'partly' or None (not tested)."""
    if holds is None:
        return 'not tested'
    if holds == 'partly':
        return 'partly holds'
    return 'holds' if holds else 'does not hold'


def figure(path: str, caption: str) -> str:
    """An embedded figure with its caption (the image's alt text is the caption too)."""
    return f'![{cell(caption)}]({path})\n\n*{caption}*'
