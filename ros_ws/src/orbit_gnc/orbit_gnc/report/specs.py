"""Plot specifications: Plotly figure dicts built without plotly's Python object layer.

A :class:`Figure` collects traces (one per axis or per run: the legend toggles each; a
double click isolates one), limit lines (dashed traces spanning the data, toggleable
too) and its axis titles, which always carry a unit (``time [h]``, ``force [N]``,
``quaternion [-]``). :meth:`Figure.spec` turns it into ``{'id', 'data', 'layout', 'config',
'caption'}``: arrays as little-endian float64 typed arrays (``{'dtype': 'f8', 'bdata': base64}``,
read natively by plotly.js), series longer than ``max_points`` reduced to the min and max
of each bucket (extremes kept, so a spike or a limit hit stays visible; the caption says so).
"""
from __future__ import annotations

import base64
import re
from dataclasses import dataclass, field

import numpy as np

# Okabe-Ito (colour-blind safe); x, y, z always blue, vermillion, green.
PALETTE = ('#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000', '#F0E442')
LIMIT_COLOUR = '#555555'
_UNIT_RE = re.compile(r'\[[^\]]+\]')


def encode(values) -> dict:
    """A plotly.js typed array: float64, little endian, base64 (NaN draws a gap)."""
    a = np.ascontiguousarray(np.asarray(values, dtype='<f8'))
    return {'dtype': 'f8', 'bdata': base64.b64encode(a.tobytes()).decode('ascii')}


def decimate(x: np.ndarray, y: np.ndarray, max_points: int) -> tuple[np.ndarray, np.ndarray, bool]:
    """At most ``max_points`` samples: the min and max of each of ``max_points // 2`` buckets.

    The first and last samples are kept; NaN samples never win a bucket. Returns
    ``(x, y, reduced)``.
    """
    n = len(x)
    if n <= max_points:
        return x, y, False
    buckets = max(1, (max_points - 2) // 2)
    edges = np.linspace(1, n - 1, buckets + 1).astype(int)
    keep = [0]
    for lo, hi in zip(edges[:-1], edges[1:]):
        if hi <= lo:
            continue
        seg = y[lo:hi]
        if np.all(np.isnan(seg)):
            keep.append(lo)
            continue
        a, b = lo + int(np.nanargmin(seg)), lo + int(np.nanargmax(seg))
        keep += sorted({a, b})
    keep.append(n - 1)
    idx = np.unique(np.asarray(keep))
    return x[idx], y[idx], True


def has_unit(label: str) -> bool:
    """Does an axis title name its unit (``[...]``)?"""
    return bool(_UNIT_RE.search(label))


@dataclass
class Line:
    name: str
    x: np.ndarray
    y: np.ndarray
    unit: str
    step: bool = False
    dash: str | None = None
    colour: str | None = None
    group: str | None = None
    show_legend: bool = True
    width: float = 1.6


@dataclass
class Figure:
    """One interactive plot; ``x_label`` and ``y_label`` must name their unit in [ ]."""

    title: str
    x_label: str
    y_label: str
    log_y: bool = False
    caption: str = ''
    link: str | None = None          # plots with the same link zoom their x axes together
    lines: list = field(default_factory=list)
    hlines: list = field(default_factory=list)   # (name, value, unit, group, show_legend, dash)
    bars: list = field(default_factory=list)     # (name, categories, values, unit, colour)
    category_axis: bool = False
    wide: bool = False               # the full width of the page (bar charts of many runs)

    def __post_init__(self):
        for label in (self.x_label, self.y_label):
            if not has_unit(label):
                raise ValueError(f'axis title {label!r} of {self.title!r} names no unit ([...])')

    def line(self, name, x, y, unit, **kw) -> 'Figure':
        self.lines.append(Line(name, np.asarray(x, float), np.asarray(y, float), unit, **kw))
        return self

    def axes(self, names, x, ys, unit, **kw) -> 'Figure':
        """One trace per column of ``ys`` (N, k), named by ``names``, coloured x, y, z."""
        ys = np.asarray(ys, float).reshape(len(x), -1)
        for i, name in enumerate(names):
            self.line(name, x, ys[:, i], unit, colour=PALETTE[i % len(PALETTE)], **kw)
        return self

    def hline(self, name, value, unit, group=None, show_legend=True, dash='dash') -> 'Figure':
        self.hlines.append((name, float(value), unit, group, show_legend, dash))
        return self

    def limits(self, name, value, unit) -> 'Figure':
        """Dashed +value and -value lines, one legend entry toggling both."""
        group = f'limit:{name}'
        self.hline(name, value, unit, group, True)
        return self.hline(name, -value, unit, group, False)

    def bar(self, name, categories, values, unit, colour=None) -> 'Figure':
        self.bars.append((name, list(categories), np.asarray(values, float), unit, colour))
        self.category_axis = True
        self.wide = True
        return self

    @property
    def n_traces(self) -> int:
        return len(self.lines) + len(self.hlines) + len(self.bars)

    def spec(self, plot_id: str, max_points: int = 4000) -> dict:
        data, reduced = [], 0
        for ln in self.lines:
            x, y, cut = decimate(ln.x, ln.y, max_points)
            reduced += cut
            tr = {'type': 'scatter', 'mode': 'lines', 'name': ln.name, 'x': encode(x), 'y': encode(y),
                  'line': {'width': ln.width, 'shape': 'hv' if ln.step else 'linear'},
                  'hovertemplate': f'%{{y:.6~g}} {ln.unit}'.rstrip()}
            if ln.colour:
                tr['line']['color'] = ln.colour
            if ln.dash:
                tr['line']['dash'] = ln.dash
            if ln.group:
                tr['legendgroup'] = ln.group
            if not ln.show_legend:
                tr['showlegend'] = False
            data.append(tr)
        if self.hlines:
            xs = [ln.x for ln in self.lines if len(ln.x)]
            lo = float(min(np.nanmin(x) for x in xs)) if xs else 0.0
            hi = float(max(np.nanmax(x) for x in xs)) if xs else 1.0
            for name, value, unit, group, show, dash in self.hlines:
                data.append({'type': 'scatter', 'mode': 'lines', 'name': name, 'x': [lo, hi],
                             'y': [value, value], 'legendgroup': group or name, 'showlegend': show,
                             'line': {'color': LIMIT_COLOUR, 'width': 1.2, 'dash': dash},
                             'hovertemplate': f'{name}: %{{y:.6~g}} {unit}<extra></extra>'})
        for i, (name, cats, values, unit, colour) in enumerate(self.bars):
            data.append({'type': 'bar', 'orientation': 'h', 'name': name, 'y': cats,
                         'x': encode(values), 'marker': {'color': colour or PALETTE[i % len(PALETTE)]},
                         'hovertemplate': f'%{{y}}: %{{x:.6~g}} {unit}<extra>{name}</extra>'})
        layout = {
            'title': {'text': self.title, 'x': 0.01, 'xanchor': 'left', 'font': {'size': 14}},
            'height': 380, 'margin': {'l': 78, 'r': 16, 't': 40, 'b': 100},
            'font': {'family': 'system-ui, -apple-system, Segoe UI, Roboto, sans-serif', 'size': 12},
            'xaxis': {'title': {'text': self.x_label}, 'hoverformat': '.6~g', 'exponentformat': 'power',
                      'showline': True, 'mirror': True, 'linecolor': '#888', 'gridcolor': '#e5e5e5'},
            'yaxis': {'title': {'text': self.y_label}, 'hoverformat': '.6~g', 'exponentformat': 'power',
                      'showline': True, 'mirror': True, 'linecolor': '#888', 'gridcolor': '#e5e5e5',
                      'type': 'log' if self.log_y else 'linear'},
            'hovermode': 'x unified' if not self.category_axis else 'closest',
            'plot_bgcolor': '#ffffff', 'paper_bgcolor': '#ffffff',
            # below the plot, in rows: the plot keeps the page's width for the data
            'legend': {'font': {'size': 11}, 'orientation': 'h', 'x': 0, 'xanchor': 'left',
                       'yref': 'container', 'y': 0.0, 'yanchor': 'bottom'},
            'meta': {'link': self.link},
        }
        if self.category_axis:
            cats = max((len(b[1]) for b in self.bars), default=1)
            layout['height'] = max(260, 130 + 18 * cats)
            layout['yaxis'].update(type='category', autorange='reversed', automargin=True,
                                   title={'text': self.y_label})
            layout['xaxis']['type'] = 'log' if self.log_y else 'linear'
            layout['yaxis'].pop('hoverformat')
            layout['barmode'] = 'overlay'   # one bar per run: no offsets
        caption = self.caption
        if reduced:
            caption = (caption + ' ' if caption else '') + (
                f'{reduced} long series drawn as the min and max of {max(1, (max_points - 2) // 2)} '
                'buckets (extremes kept).')
        return {'id': plot_id, 'data': data, 'layout': layout, 'caption': caption, 'wide': self.wide,
                'config': {'responsive': True, 'displaylogo': False,
                           'toImageButtonOptions': {'format': 'svg', 'filename': plot_id}}}


def time_axis(t_end_s: float) -> tuple[float, str]:
    """``(scale, unit)`` of a time axis spanning ``t_end_s``: s up to 2 h, h up to 3 d, else d."""
    if t_end_s <= 7200:
        return 1.0, 's'
    if t_end_s <= 3 * 86400:
        return 3600.0, 'h'
    return 86400.0, 'd'
