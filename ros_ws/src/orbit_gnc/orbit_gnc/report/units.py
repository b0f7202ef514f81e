"""Units from metric names, and values as a person reads them.

The project names units in its keys (``settle_time_s``, ``peak_force_N``, ``delta_v_m_s``,
``keep_delta_v_m_s_per_orbit``, ``solve_ms_median``): :func:`split_key` finds the unit
tokens; :func:`fmt_value` writes the value with its unit in human scale (seconds up to
minutes, then hours, then days; metres up to 10 km, then km), counts without Python reprs
(``ok 339, soft_constraints 2``) and ``never`` for a time that was not reached.
"""
from __future__ import annotations

import math

# token sequences of a unit in a key, longest first: (tokens, unit text)
_UNITS = [
    (('m', 's', 'per', 'orbit'), 'm/s per orbit'),
    (('m', 's2'), 'm/s²'), (('m', 's'), 'm/s'), (('deg', 's'), 'deg/s'), (('rad', 's'), 'rad/s'),
    (('N', 'm', 's'), 'N m s'), (('Nms',), 'N m s'), (('N', 'm'), 'N m'), (('Nm',), 'N m'),
    (('N',), 'N'), (('ms',), 'ms'), (('s',), 's'), (('km',), 'km'), (('m',), 'm'),
    (('deg',), 'deg'), (('rad',), 'rad'), (('kg',), 'kg'), (('Hz',), 'Hz'),
]
TIME_WORDS = ('time', 'settle', 'approach', 'duration')


def split_key(key: str) -> tuple[str, str, str]:
    """``(name, unit, qualifier)`` of a metric key: ``solve_ms_median`` -> ``('solve', 'ms', 'median')``.

    The unit is '' when the key names none (``euler_singular_steps``).
    """
    tokens = key.split('_')
    for i in range(1, len(tokens)):
        for seq, unit in _UNITS:
            if tuple(tokens[i:i + len(seq)]) == seq:
                return ' '.join(tokens[:i]), unit, ' '.join(tokens[i + len(seq):])
    return key.replace('_', ' '), '', ''


def header(key: str) -> str:
    """A table header for ``key``: its name, the qualifier in brackets, the unit in [ ]."""
    name, unit, qual = split_key(key)
    text = name + (f' ({qual})' if qual else '')
    return text + (f' [{unit}]' if unit else '')


def fmt_number(v: float, digits: int = 4) -> str:
    """``v`` in ``digits`` significant digits, thousands grouped, no trailing zeros."""
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    if isinstance(v, int):
        return f'{v:,}'
    if not math.isfinite(v):
        return str(v)
    a = abs(v)
    if a == 0:
        return '0'
    if 1e-3 <= a < 1e7:
        if a >= 10 ** digits:
            return f'{v:,.0f}'
        decimals = max(0, digits - 1 - int(math.floor(math.log10(a))))
        text = f'{v:,.{decimals}f}'
        return text.rstrip('0').rstrip('.') if '.' in text else text
    return f'{v:.{digits - 1}e}'.replace('e+0', 'e+').replace('e-0', 'e-')


def fmt_duration(s: float) -> str:
    """Seconds under 10 min, then grouped seconds with minutes, hours, days."""
    a = abs(s)
    if a < 600:
        return f'{fmt_number(s)} s'
    if a < 7200:
        return f'{s:,.0f} s ({s / 60:.0f} min)'
    if a < 2 * 86400:
        return f'{s / 3600:.2f} h'
    return f'{s / 86400:.2f} d'


def fmt_with_unit(v: float, unit: str) -> str:
    """One number with its unit in human scale."""
    if unit == 's':
        return fmt_duration(v)
    if unit == 'm' and abs(v) >= 1e4:
        return f'{fmt_number(v / 1e3)} km'
    return f'{fmt_number(v)} {unit}'.rstrip()


def fmt_value(key: str, v) -> str:
    """``v`` of metric ``key`` for a table cell: unit included, no Python repr."""
    name, unit, _ = split_key(key)
    if v is None:
        return 'never' if any(w in key for w in TIME_WORDS) else '–'
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    if isinstance(v, (int, float)):
        return fmt_with_unit(v, unit) if unit else fmt_number(v)
    if isinstance(v, str):
        return v
    if isinstance(v, dict):
        return ', '.join(f'{k} {fmt_value(str(k), x)}' for k, x in v.items()) or '–'
    if isinstance(v, (list, tuple)):
        if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            if unit == 'm' and any(abs(x) >= 1e4 for x in v):
                return ', '.join(fmt_number(x / 1e3) for x in v) + ' km'
            return ', '.join(fmt_number(x) for x in v) + (f' {unit}' if unit else '')
        return ', '.join(fmt_value(key, x) for x in v)
    return str(v)
