"""The report of an experiment: every run, the metrics table, the claims, the parameters.

Input: the ``results.json`` that ``orbit-gnc experiment leo|geo --out DIR`` writes (a
``runs`` mapping of run name -> metric dict, and the experiment's own keys). Sections:

- **Claims**: the paper-claim verdicts, where results.json has them (a ``claims`` key: a
  list of ``{claim, verdict, detail}`` dicts, or a mapping of claim -> verdict or -> such a
  dict, possibly grouped one level deeper); each verdict as a coloured word.
- **Metrics**: one row per run, one column per metric, with units, sortable.
- **Runs compared**: one bar chart per numeric metric, every run a bar; runs grouped by
  controller (LEO) or gain reading (GEO) into legend entries that toggle; a log axis where
  the values span more than two decades; times in s, h or d, lengths in m or km.
- **Parameters and scenario**: everything else in results.json (bounds, orbit, gains ...).
- **Figures**: the experiment's PNG figures of the folder, inline, with report.md's captions.
- **report.md**: the experiment's own report, as written.

results.json holds metrics, not trajectories: time series of a run are in its figures, or
in a bag of the same scenario (``orbit-gnc launch SCENARIO --bag DIR``, then report that).
"""
from __future__ import annotations

import base64
import re
from pathlib import Path

import numpy as np
import yaml

from orbit_gnc.report.page import Html, Report, Section, Table, badge, esc, para, pre
from orbit_gnc.report.source import load_results
from orbit_gnc.report.specs import PALETTE, Figure, time_axis
from orbit_gnc.report.units import fmt_value, header, split_key

CLAIM_KEYS = ('claims', 'paper_claims', 'verdicts')
_TEXT = ('claim', 'statement', 'text', 'title', 'name')
_VERDICT = ('verdict', 'status', 'result', 'outcome', 'holds', 'reproduced')
_DETAIL = ('detail', 'details', 'evidence', 'measured', 'explanation', 'why', 'reason', 'note')
GROUP_BY = ('gain_unit', 'controller', 'coupling')


def kind_of(res: dict) -> str:
    if 'bounds' in res and 'parameters' in res:
        return 'leo'
    if 'durations_s' in res or 'figure_gain_unit' in res:
        return 'geo'
    return 'experiment'


# ------------------------------------------------------------------------------ claims
def _is_claim(d) -> bool:
    return isinstance(d, dict) and any(k in d for k in _TEXT + _VERDICT)


def _verdict_text(v) -> str:
    if isinstance(v, bool):
        return 'holds' if v else 'does not hold'
    return '' if v is None else str(v)


def _one_claim(group: str, d: dict, key: str = '') -> tuple:
    text = next((str(d[k]) for k in _TEXT if d.get(k) not in (None, '')), key)
    if d.get('id') not in (None, '') and str(d['id']) not in text:
        text = f"{d['id']}: {text}"
    verdict = next((_verdict_text(d[k]) for k in _VERDICT if k in d), '')
    detail = next((str(d[k]) for k in _DETAIL if d.get(k) not in (None, '')), '')
    used = set(_TEXT + _VERDICT + _DETAIL + ('id',))
    extra = [f'{k}: {fmt_value(k, v)}' for k, v in d.items() if k not in used]
    return group, text, verdict, '; '.join(x for x in [detail] + extra if x)


def find_claims(res: dict) -> list[tuple[str, str, str, str]]:
    """``[(group, claim, verdict, detail)]`` of results.json's claims (empty if it has none)."""
    src = next((res[k] for k in CLAIM_KEYS if res.get(k)), None)
    out: list = []

    def walk(node, group: str):
        if isinstance(node, list):
            for item in node:
                if _is_claim(item):
                    out.append(_one_claim(group, item))
                elif isinstance(item, (list, dict)):
                    walk(item, group)
                else:
                    out.append((group, str(item), '', ''))
        elif isinstance(node, dict):
            if _is_claim(node):
                out.append(_one_claim(group, node))
                return
            for k, v in node.items():
                if _is_claim(v):
                    out.append(_one_claim(group, v, str(k)))
                elif isinstance(v, (list, dict)):
                    walk(v, f'{group} / {k}' if group else str(k))
                else:
                    out.append((group, str(k), _verdict_text(v), ''))

    walk(src, '')
    # a verdict written as a sentence: the word(s) before ':' are the verdict
    split = []
    for g, c, v, d in out:
        m = re.match(r'^\s*([^:.;]{1,40})[:;.]\s+(.*)$', v, flags=re.S)
        if m and len(v) > 40:
            v, d = m.group(1), (m.group(2) + ('; ' + d if d else ''))
        split.append((g, c, v, d))
    return split


# ------------------------------------------------------------------------------ report
def experiment_report(path: Path, max_points: int = 4000) -> Report:
    """The :class:`Report` of the experiment whose results.json is ``path``.

    Raises
    ------
    orbit_gnc.graph.preflight.InputError
        Not an experiment's results.
    """
    res = load_results(path)
    folder = path.parent
    kind = kind_of(res)
    runs = res['runs']
    name = {'leo': f"LEO experiment ({res.get('scenario', '?')})",
            'geo': f"GEO experiment ({res.get('paper', 'paper 001')})"}.get(kind, f'experiment {folder.name}')
    meta = [('runs', str(len(runs))), ('folder', str(folder.resolve()))]
    if kind == 'geo':
        meta += [('gain reading of the figures', str(res.get('figure_gain_unit', '?'))),
                 ('attitude law', str(res.get('attitude_control_law', '?')))]
        if res.get('wall_time_s') is not None:
            meta.append(('wall time', fmt_value('wall_time_s', res['wall_time_s'])))
    if kind == 'leo':
        p = res.get('parameters', {})
        if 'orbit' in p:
            meta.append(('orbit', f"{p['orbit'].get('altitude_m', 0) / 1e3:.0f} km"))
        if 'simulation' in p:
            meta += [('duration', fmt_value('duration_s', p['simulation'].get('duration_s'))),
                     ('control step', fmt_value('control_dt_s', p['simulation'].get('control_dt_s')))]
    rep = Report(title=f'Experiment report: {name}', kind='experiment', max_points=max_points,
                 subtitle=f'results {path.resolve()}', meta=meta)

    claims = find_claims(res)
    cs = Section('claims', 'Paper claims')
    rep.sections.append(cs)
    if claims:
        show_group = any(g for g, *_ in claims)
        rows = [([g] if show_group else []) + [c, badge(v) if v else '–', d] for g, c, v, d in claims]
        cs.add(Table((['group'] if show_group else []) + ['claim', 'verdict', 'measured / why'], rows,
                     caption=f'{len(claims)} claims, as results.json states them.', cls='claims'))
    else:
        cs.add(Html('<p class="note">results.json holds no claim verdicts (no '
                    + ' / '.join(f'<code>{k}</code>' for k in CLAIM_KEYS)
                    + ' key); the experiment\'s report.md discusses them (below).</p>'))

    keys: list[str] = []
    for r in runs.values():
        keys += [k for k in r if k not in keys]
    ms = Section('metrics', 'Metrics of every run')
    rep.sections.append(ms)
    ms.add(Table(['run'] + [header(k) for k in keys],
                 [[n] + [fmt_value(k, r.get(k)) for k in keys] for n, r in runs.items()],
                 caption='Click a column header to sort.', cls='metrics'))

    rs = Section('runs', 'Runs compared')
    rep.sections.append(rs)
    numeric = [k for k in keys if any(isinstance(r.get(k), (int, float)) and not isinstance(r.get(k), bool)
                                      for r in runs.values())]
    group_key = next((g for g in GROUP_BY if len({str(r.get(g)) for r in runs.values()}) > 1), None)
    for k in numeric:
        rs.add(_metric_bars(runs, k, group_key))
    if group_key:
        rs.blocks.insert(0, para(f'Bars coloured by {group_key.replace("_", " ")} (click a legend entry '
                                 'to hide or show those runs).'))

    ps = Section('parameters', 'Parameters and scenario')
    rep.sections.append(ps)
    rest = {k: v for k, v in res.items() if k != 'runs' and k not in CLAIM_KEYS}
    flat = [(k, v) for k, v in rest.items() if not isinstance(v, (dict, list))]
    if flat:
        ps.add(Table(['key', 'value'], [[header(k), fmt_value(k, v)] for k, v in flat]))
    for k, v in rest.items():
        if isinstance(v, dict) and v and all(not isinstance(x, (dict, list)) or
                                             (isinstance(x, list) and len(x) <= 6) for x in v.values()):
            ps.add(Table([k, 'value'], [[header(kk), fmt_value(kk, vv)] for kk, vv in v.items()]))
        elif isinstance(v, (dict, list)) and v:
            ps.add(pre(yaml.safe_dump(v, sort_keys=False, default_flow_style=None, width=100), k,
                       open_=True))

    fs = Section('figures', "The experiment's figures")
    rep.sections.append(fs)
    _figures(fs, folder)
    md = folder / 'report.md'
    if md.is_file():
        rs_md = Section('report-md', 'report.md')
        rep.sections.append(rs_md)
        rs_md.add(pre(md.read_text(encoding='utf-8', errors='replace'), 'report.md as the experiment wrote it'))
    return rep


def _metric_bars(runs: dict, key: str, group_key: str | None) -> Figure:
    _, unit, _ = split_key(key)
    vals = {n: r.get(key) for n, r in runs.items()}
    nums = np.array([v if isinstance(v, (int, float)) and not isinstance(v, bool) else np.nan
                     for v in vals.values()], float)
    scale, shown = 1.0, unit
    finite = nums[np.isfinite(nums)]
    if unit == 's' and finite.size:
        scale, shown = time_axis(float(np.max(np.abs(finite))))
    elif unit == 'm' and finite.size and np.max(np.abs(finite)) >= 1e4:
        scale, shown = 1e3, 'km'
    pos = finite[finite > 0]
    log = bool(finite.size and np.all(finite >= 0) and pos.size and pos.max() / pos.min() > 1e2)
    cats = []
    for (n, v), x in zip(vals.items(), nums):
        tag = ''
        if v is None:
            tag = ' (never)' if any(w in key for w in ('time', 'settle', 'approach')) else ' (–)'
        elif not np.isfinite(x):
            tag = ' (–)'
        elif log and x <= 0:
            tag = ' (0)'
        cats.append(n + tag)
    name, _, qual = split_key(key)
    title = header(key).split(' [')[0]
    fig = Figure(title, f'{name}{" " + qual if qual else ""} [{shown or "-"}]', 'run [-]', log_y=log,
                 caption=f'{key}' + ('; log axis' if log else '') + ('; runs with no value are marked '
                                                                     'in brackets' if '(' in ''.join(cats) else ''))
    groups: dict[str, list[int]] = {}
    for i, r in enumerate(runs.values()):
        groups.setdefault(str(r.get(group_key)) if group_key else key, []).append(i)
    for j, (g, idx) in enumerate(groups.items()):
        y = np.full(len(cats), np.nan)
        y[idx] = nums[idx] / scale
        if log:
            y[y <= 0] = np.nan
        fig.bar(g if group_key else title, cats, y, shown, colour=PALETTE[j % len(PALETTE)])
    return fig


def _figures(sec: Section, folder: Path) -> None:
    md = folder / 'report.md'
    alt = {}
    if md.is_file():
        for text, target in re.findall(r'!\[([^\]]*)\]\(([^)\s]+)\)', md.read_text(encoding='utf-8',
                                                                                    errors='replace')):
            alt[Path(target).name] = text
    pngs = sorted(folder.glob('*.png'))
    if not pngs:
        sec.add(para('No figure in the folder.'))
        return
    items = []
    for p in pngs:
        data = base64.b64encode(p.read_bytes()).decode('ascii')
        cap = alt.get(p.name) or p.stem.replace('_', ' ')
        items.append(f'<figure><a href="#{esc(p.stem)}" title="{esc(p.name)}"><img class="figure" id="{esc(p.stem)}" '
                     f'alt="{esc(cap)}" src="data:image/png;base64,{data}"></a>'
                     f'<figcaption>{esc(p.name)}: {esc(cap)}</figcaption></figure>')
    sec.add(para(f'{len(pngs)} PNG figures of {folder}, inline (static; the plots above are interactive).'),
            Html('<div class="figs">' + ''.join(items) + '</div>'))
