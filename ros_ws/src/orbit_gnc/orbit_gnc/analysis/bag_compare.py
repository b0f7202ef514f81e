"""Side-by-side metrics table of two bags (e.g. MPC against LQR; LEO or GEO metric sets)."""
from __future__ import annotations

LABELS = {
    'settle_time_s': 'settle time [s]',
    'peak_force_N': 'peak force [N]',
    'delta_v_m_s': 'delta-v [m/s]',
    'min_radial_m': 'min radial [m]',
    'thrust_violation_N': 'thrust violation [N]',
    'keep_delta_v_m_s_per_orbit': 'keep delta-v [m/s/orbit]',
    'final_position_error_m': 'final |r| [m]',
    # GEO (orbit_gnc_core.geo.layout.METRIC_NAMES)
    'approach_time_s': 'approach time [s]',
    'max_out_of_plane_m': 'max out of plane [m]',
    'attitude_settle_time_s': 'attitude settle time [s]',
    'peak_torque_Nm': 'peak torque [N m]',
    'torque_impulse_Nms': 'torque impulse [N m s]',
    'force_variation_N': 'force variation [N]',
    'torque_variation_Nm': 'torque variation [N m]',
    'final_range_m': 'final range [m]',
    'final_attitude_error_deg': 'final attitude error [deg]',
    'euler_singular_steps': 'Euler-singular steps',
    'diverged': 'diverged',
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
        if key not in a and key not in b:   # the other mission's metric
            continue
        va, vb = a.get(key), b.get(key)
        diff = (vb - va) if isinstance(va, (int, float)) and isinstance(vb, (int, float)) \
            and not isinstance(va, bool) and not isinstance(vb, bool) else None
        rows.append((label, _fmt(va), _fmt(vb), _fmt(diff) if diff is not None else ''))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = ['  '.join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, '  '.join('-' * w for w in widths))
    return '\n'.join(lines)


def spacecraft_table(per: dict[str, dict]) -> str:
    """Aligned text table of per-spacecraft metrics: one row per spacecraft.

    Columns are the metric keys (sorted, as ``bag metrics`` prints one
    spacecraft); values print as they do there.
    """
    from orbit_gnc.analysis.series import label
    keys = sorted({k for m in per.values() for k in m})
    rows = [('spacecraft', *keys)]
    rows += [(label(name), *(str(m.get(k, '-')) for k in keys)) for name, m in per.items()]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ['  '.join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, '  '.join('-' * w for w in widths))
    return '\n'.join(lines)


def compare_by_spacecraft(name_a: str, a: dict[str, dict], name_b: str,
                          b: dict[str, dict]) -> str:
    """:func:`compare_table` for each spacecraft of two per-spacecraft metric dicts.

    One spacecraft on each side is compared whatever their names; otherwise
    spacecraft are paired by name, and one found on one side only is named.
    """
    from orbit_gnc.analysis.series import label
    if len(a) == 1 and len(b) == 1:
        return compare_table(name_a, next(iter(a.values())), name_b, next(iter(b.values())))
    blocks = [f'spacecraft {label(n)}\n' + compare_table(name_a, a[n], name_b, b[n])
              for n in a if n in b]
    only = [f'spacecraft {label(n)}: only in {side}'
            for side, x, y in (('A', a, b), ('B', b, a)) for n in x if n not in y]
    return '\n\n'.join(blocks + (['\n'.join(only)] if only else []))
