"""The HTML page of a report: sections of text, tables and plots, everything inline.

:class:`Report` holds :class:`Section` s whose blocks are :class:`Html` (trusted markup built
here), :class:`Table` (cells are escaped) and :class:`orbit_gnc.report.specs.Figure`.
:func:`render_page` writes one document: the CSS, Plotly's bundle (``plotly.offline.get_plotlyjs``,
the plotly.js build shipped in the ``plotly`` wheel) inline in the head, one ``div.plot`` per
figure, their specs as one JSON script element, and a start-up script that draws every plot
and then sets ``window.__orbitReport = {plots, drawn, failed, done}`` (the browser test reads
it). Nothing is fetched: no ``src=`` or ``href=`` leaves the file.
"""
from __future__ import annotations

import datetime as _dt
import html as _html
import json
import re
from dataclasses import dataclass, field

from orbit_gnc.report.specs import Figure


@dataclass
class Html:
    """Markup taken as it is (built by this package, values escaped with :func:`esc`)."""

    text: str


@dataclass
class Table:
    headers: list
    rows: list                  # cells: str (escaped here) or Html
    caption: str = ''
    cls: str = ''


@dataclass
class Section:
    id: str
    title: str
    blocks: list = field(default_factory=list)
    children: list = field(default_factory=list)

    def add(self, *blocks) -> 'Section':
        self.blocks += [b for b in blocks if b is not None]
        return self

    def walk(self):
        yield self
        for c in self.children:
            yield from c.walk()


@dataclass
class Report:
    title: str
    subtitle: str = ''
    kind: str = ''
    meta: list = field(default_factory=list)      # (label, value) pairs under the title
    sections: list = field(default_factory=list)
    max_points: int = 4000

    def _blocks(self):
        for s in self.sections:
            for sec in s.walk():
                yield from sec.blocks

    def plot_count(self) -> int:
        return sum(isinstance(b, Figure) for b in self._blocks())

    def table_count(self) -> int:
        return sum(isinstance(b, Table) for b in self._blocks())


def esc(text) -> str:
    return _html.escape(str(text), quote=True)


def slug(text: str) -> str:
    return re.sub(r'[^a-z0-9]+', '-', str(text).lower()).strip('-') or 'section'


def badge(verdict: str) -> Html:
    """A coloured verdict word: grey untestable, amber partly, red not, green holds/reproduced."""
    v = str(verdict)
    low = v.lower()
    if re.search(r'\b(not testable|untestable|n/a|unknown|undecided)\b', low):
        cls = 'v-na'
    elif re.search(r'\b(partly|partial|partially)\b', low):
        cls = 'v-part'
    elif re.search(r'\b(not|fails?|failed|diverge[sd]?|no)\b', low):
        cls = 'v-no'
    elif re.search(r'\b(holds?|reproduced|yes|pass(es|ed)?|confirmed|ok)\b', low):
        cls = 'v-yes'
    else:
        cls = 'v-na'
    return Html(f'<span class="verdict {cls}">{esc(v)}</span>')


def pre(text: str, summary: str | None = None, open_: bool = False) -> Html:
    body = f'<pre>{esc(text)}</pre>'
    if summary is None:
        return Html(body)
    return Html(f'<details{" open" if open_ else ""}><summary>{esc(summary)}</summary>{body}</details>')


def para(text: str) -> Html:
    return Html(f'<p>{esc(text)}</p>')


def _plotly_js() -> tuple[str, str]:
    from plotly.offline import get_plotlyjs, get_plotlyjs_version
    js = get_plotlyjs()
    return re.sub(r'</(script)', r'<\\/\1', js, flags=re.I), get_plotlyjs_version()


def _table(t: Table) -> str:
    cells = lambda c: c.text if isinstance(c, Html) else esc(c)  # noqa: E731
    head = ''.join(f'<th>{esc(h)}</th>' for h in t.headers)
    rows = ''.join('<tr>' + ''.join(f'<td>{cells(c)}</td>' for c in r) + '</tr>' for r in t.rows)
    cap = f'<p class="note table-caption">{esc(t.caption)}</p>' if t.caption else ''
    return (f'{cap}<div class="table-wrap"><table class="data {esc(t.cls)}"><thead><tr>{head}</tr>'
            f'</thead><tbody>{rows}</tbody></table></div>')


def _render_section(sec: Section, level: int, specs: list, max_points: int) -> str:
    out = [f'<section id="{esc(sec.id)}"><h{level}>{esc(sec.title)}</h{level}>']
    grid: list[str] = []

    def flush():
        if grid:
            out.append('<div class="plots">' + ''.join(grid) + '</div>')
            grid.clear()

    for b in sec.blocks:
        if isinstance(b, Figure):
            pid = f'plot{len(specs) + 1}'
            spec = b.spec(pid, max_points)
            specs.append({k: spec[k] for k in ('id', 'data', 'layout', 'config')})
            cap = f'<figcaption>{esc(spec["caption"])}</figcaption>' if spec['caption'] else ''
            grid.append(f'<figure class="plot-box{" wide" if spec["wide"] else ""}"><div class="plot" id="{pid}" '
                        f'data-traces="{len(spec["data"])}"></div>{cap}</figure>')
            continue
        flush()
        out.append(_table(b) if isinstance(b, Table) else b.text)
    flush()
    for c in sec.children:
        out.append(_render_section(c, min(level + 1, 4), specs, max_points))
    out.append('</section>')
    return '\n'.join(out)


def _toc(sections: list) -> str:
    def item(s: Section, depth: int) -> str:
        kids = ''
        if s.children and depth < 2:
            kids = '<ul>' + ''.join(item(c, depth + 1) for c in s.children) + '</ul>'
        return f'<li><a href="#{esc(s.id)}">{esc(s.title)}</a>{kids}</li>'
    return '<ul>' + ''.join(item(s, 0) for s in sections) + '</ul>'


def render_page(rep: Report) -> str:
    """The whole document of ``rep``."""
    specs: list = []
    body = '\n'.join(_render_section(s, 2, specs, rep.max_points) for s in rep.sections)
    js, version = _plotly_js()
    data = json.dumps(specs, separators=(',', ':'), allow_nan=False).replace('<', '\\u003c')
    meta = ''.join(f'<div><dt>{esc(k)}</dt><dd>{esc(v)}</dd></div>' for k, v in rep.meta)
    now = _dt.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')
    return f'''<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="orbit-gnc report">
<title>{esc(rep.title)}</title>
<style>{CSS}</style>
<script>/* plotly.js {esc(version)} (MIT), bundled inline by orbit-gnc report */
{js}</script>
</head>
<body data-report-kind="{esc(rep.kind)}">
<nav class="toc"><div class="toc-title">Contents</div>{_toc(rep.sections)}
<label class="link"><input type="checkbox" id="link-axes" checked> zoom all time axes together</label>
</nav>
<main>
<header><h1>{esc(rep.title)}</h1><p class="sub">{esc(rep.subtitle)}</p><dl class="meta">{meta}</dl>
<p class="hint">Plots: drag to zoom, double-click to reset, hover for values; click a legend entry to
hide or show that trace (an axis, a run, a limit), double-click it to show it alone. The camera icon
saves a plot as SVG.</p></header>
{body}
<footer>Written by <code>orbit-gnc report</code> on {esc(now)}; plotly.js {esc(version)} inline;
{len(specs)} plots.</footer>
</main>
<script type="application/json" id="orbit-report-plots">{data}</script>
<script>{BOOT}</script>
</body>
</html>
'''


CSS = '''
:root { --fg:#1d2330; --muted:#5b6476; --line:#d9dde5; --bg:#f6f7f9; --accent:#0072B2; }
* { box-sizing: border-box; }
body { margin:0; font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif; color:var(--fg);
       background:var(--bg); display:flex; }
nav.toc { position:sticky; top:0; align-self:flex-start; height:100vh; overflow:auto; width:250px;
          flex:none; padding:16px 12px; border-right:1px solid var(--line); background:#fff; font-size:13px; }
nav.toc ul { list-style:none; padding-left:10px; margin:4px 0; }
nav.toc > ul { padding-left:0; }
nav.toc a { color:var(--fg); text-decoration:none; } nav.toc a:hover { color:var(--accent); }
.toc-title { font-weight:600; margin-bottom:6px; }
label.link { display:block; margin-top:14px; color:var(--muted); }
main { flex:1; min-width:0; padding:20px 28px 40px; max-width:1500px; }
header h1 { margin:0 0 4px; font-size:22px; }
.sub { margin:0 0 10px; color:var(--muted); }
dl.meta { display:flex; flex-wrap:wrap; gap:4px 22px; margin:0 0 8px; }
dl.meta div { display:flex; gap:6px; } dl.meta dt { color:var(--muted); } dl.meta dd { margin:0; font-weight:500; }
.hint { color:var(--muted); font-size:12.5px; margin:6px 0 0; }
section { margin-top:22px; }
section > section { margin-top:16px; }
h2 { font-size:18px; border-bottom:1px solid var(--line); padding-bottom:4px; margin:0 0 10px; }
h3 { font-size:15.5px; margin:0 0 8px; } h4 { font-size:14px; margin:0 0 6px; }
.plots { display:grid; grid-template-columns:repeat(auto-fill, minmax(500px, 1fr)); gap:12px; }
figure.plot-box.wide { grid-column:1 / -1; }
figure.plot-box { margin:0; background:#fff; border:1px solid var(--line); border-radius:6px; padding:4px; }
figure.plot-box figcaption { font-size:12px; color:var(--muted); padding:2px 8px 6px; }
.plot { width:100%; min-height:260px; }
.table-wrap { overflow-x:auto; margin:6px 0 12px; }
table.data { border-collapse:collapse; background:#fff; font-size:12.5px; }
p.table-caption { margin:8px 0 2px; font-size:12.5px; }
table.data th, table.data td { border:1px solid var(--line); padding:4px 8px; text-align:left; vertical-align:top; }
table.data th { background:#eef1f5; cursor:pointer; white-space:nowrap; }
table.data td { font-variant-numeric:tabular-nums; }
table.metrics td { white-space:nowrap; }
table.data tr:nth-child(even) td { background:#fafbfc; }
pre { background:#fff; border:1px solid var(--line); border-radius:6px; padding:10px; overflow:auto;
      max-height:520px; font-size:12px; }
details { margin:6px 0 10px; } summary { cursor:pointer; color:var(--accent); }
.verdict { display:inline-block; padding:1px 7px; border-radius:10px; font-weight:600; font-size:12px; }
.v-yes { background:#dff3e6; color:#11623a; } .v-no { background:#fbe1dc; color:#8a2413; }
.v-part { background:#fdf0d3; color:#7a5200; } .v-na { background:#e8ebf0; color:#3b4252; }
.note { color:var(--muted); }
img.figure { max-width:100%; border:1px solid var(--line); border-radius:6px; background:#fff; }
.figs { display:grid; grid-template-columns:repeat(auto-fill, minmax(420px, 1fr)); gap:12px; }
.figs figure { margin:0; } .figs figcaption { font-size:12px; color:var(--muted); }
footer { margin-top:30px; color:var(--muted); font-size:12px; }
@media (max-width: 900px) { body { display:block; } nav.toc { position:static; width:auto; height:auto; } }
'''

BOOT = r'''
(function () {
  var specs = JSON.parse(document.getElementById('orbit-report-plots').textContent);
  var state = window.__orbitReport = {plots: specs.length, drawn: 0, failed: [], done: false};
  var divs = [];
  var jobs = specs.map(function (s) {
    var el = document.getElementById(s.id);
    divs.push(el);
    return Plotly.newPlot(el, s.data, s.layout, s.config).then(function () { state.drawn += 1; })
      .catch(function (e) { state.failed.push(s.id + ': ' + e); console.error('plot ' + s.id, e); });
  });
  Promise.all(jobs).then(function () { linkAxes(divs); state.done = true;
    document.body.setAttribute('data-report-ready', '1'); });

  function linkAxes(all) {
    var busy = false;
    all.forEach(function (d) {
      if (!d.on) return;
      d.on('plotly_relayout', function (ev) {
        var box = document.getElementById('link-axes');
        var link = d.layout && d.layout.meta && d.layout.meta.link;
        if (busy || !link || (box && !box.checked)) return;
        var upd = null;
        if (ev['xaxis.autorange']) upd = {'xaxis.autorange': true};
        else if ('xaxis.range[0]' in ev) upd = {'xaxis.range': [ev['xaxis.range[0]'], ev['xaxis.range[1]']]};
        else if (ev['xaxis.range']) upd = {'xaxis.range': ev['xaxis.range']};
        if (!upd) return;
        busy = true;
        var peers = all.filter(function (o) { return o !== d && o.layout && o.layout.meta &&
                                                   o.layout.meta.link === link; });
        Promise.all(peers.map(function (o) { return Plotly.relayout(o, upd); }))
          .then(function () { busy = false; }, function () { busy = false; });
      });
    });
  }

  document.querySelectorAll('table.data').forEach(function (t) {
    t.querySelectorAll('th').forEach(function (th, col) {
      th.title = 'sort by this column';
      th.addEventListener('click', function () {
        var body = t.tBodies[0], rows = Array.prototype.slice.call(body.rows);
        var dir = th.getAttribute('data-dir') === 'asc' ? -1 : 1;
        th.setAttribute('data-dir', dir === 1 ? 'asc' : 'desc');
        var key = function (r) { var s = r.cells[col] ? r.cells[col].textContent : '';
          var n = parseFloat(s.replace(/,/g, '')); return isNaN(n) ? s : n; };
        rows.sort(function (a, b) { var x = key(a), y = key(b);
          if (typeof x === typeof y) return (x < y ? -1 : x > y ? 1 : 0) * dir;
          return (typeof x === 'number' ? -1 : 1) * dir; });
        rows.forEach(function (r) { body.appendChild(r); });
      });
    });
  });
})();
'''
