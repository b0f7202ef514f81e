"""One figure style for experiments and bags: fonts, resolution, colours and time axes.

Every PNG the project writes (``experiment leo|geo``, ``bag plot``) goes through
:func:`apply_style` and :func:`save_figure`, so the figures share one look and a
controller keeps its colour from one figure to the next.

>>> time_axis(6 * 3600.0)
(3600.0, 'h')
>>> color_for('mpc') == color_for('mpc__np80')
True
"""
from __future__ import annotations

from pathlib import Path

DPI = 150                      # PNG resolution [dots per inch]
HILL_AXES = ('x (radial)', 'y (along-track)', 'z (normal)')
BODY_AXES = ('x body', 'y body', 'z body')
LIMIT_STYLE = {'color': '0.25', 'ls': '--', 'lw': 0.9}      # thrust, torque and output limits
BAND_STYLE = {'color': 'tab:green', 'alpha': 0.12, 'lw': 0}  # settle bands

# A controller family keeps its colour in every figure (a run's label starts with it).
_FAMILY_COLOURS = (
    ('mpc_fuel', 'tab:green'), ('mpc_stable', 'tab:purple'), ('lqr_saturated', 'tab:red'),
    ('lqr', 'tab:orange'), ('mpc', 'tab:blue'), ('pd', 'tab:brown'), ('none', '0.5'),
)
_CYCLE = ('tab:cyan', 'tab:olive', 'tab:pink', 'tab:gray', 'navy', 'maroon')


def apply_style(plt) -> None:
    """Set the shared rcParams on ``matplotlib.pyplot`` (call once before drawing)."""
    plt.rcParams.update({
        'figure.dpi': 100, 'savefig.dpi': DPI, 'savefig.bbox': 'tight',
        'font.size': 10, 'axes.titlesize': 11, 'axes.labelsize': 10, 'legend.fontsize': 8.5,
        'xtick.labelsize': 9, 'ytick.labelsize': 9, 'lines.linewidth': 1.3,
        'axes.grid': True, 'grid.alpha': 0.3, 'axes.spines.top': False,
        'axes.spines.right': False, 'legend.framealpha': 0.85,
    })


def color_for(label: str, index: int = 0) -> str:
    """The colour of a run: its controller family's (label prefix), else a cycle by ``index``."""
    name = label.lower()
    for family, colour in _FAMILY_COLOURS:
        if name.startswith(family):
            return colour
    return _CYCLE[index % len(_CYCLE)]


def time_axis(span_s: float) -> tuple[float, str]:
    """(seconds per unit, unit name) that keeps a time axis of ``span_s`` readable."""
    if span_s <= 600.0:
        return 1.0, 's'
    if span_s <= 3 * 3600.0:
        return 60.0, 'min'
    if span_s <= 3 * 86400.0:
        return 3600.0, 'h'
    return 86400.0, 'd'


def save_figure(fig, path: str | Path) -> Path:
    """Write ``fig`` as PNG at :data:`DPI` and close it; return the path."""
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path
