"""Side-by-side metrics table of two bags (e.g. MPC against LQR)."""
from __future__ import annotations

LABELS = {
    'settle_time_s': 'settle time [s]',
    'peak_force_N': 'peak force [N]',
    'delta_v_m_s': 'delta-v [m/s]',
    'min_radial_m': 'min radial [m]',
    'thrust_violation_N': 'thrust violation [N]',
    'keep_delta_v_m_s_per_orbit': 'keep delta-v [m/s/orbit]',
    'final_position_error_m': 'final |r| [m]',
    'samples': 'samples',
}


def _fmt(v) -> str:
    if v is None:
        return '-'
    if isinstance(v, float):
        return f'{v:.6g}'
    return str(v)


def compare_table(name_a: str, a: dict, name_b: str, b: dict) -> str:
    """Return an aligned text table: metric, A, B, B - A."""
    rows = [('metric', name_a, name_b, 'B - A'),
            ('scenario', str(a.get('scenario', '')), str(b.get('scenario', '')), '')]
    for key, label in LABELS.items():
        va, vb = a.get(key), b.get(key)
        diff = (vb - va) if isinstance(va, (int, float)) and isinstance(vb, (int, float)) \
            else None
        rows.append((label, _fmt(va), _fmt(vb), _fmt(diff) if diff is not None else ''))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = ['  '.join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, '  '.join('-' * w for w in widths))
    return '\n'.join(lines)
