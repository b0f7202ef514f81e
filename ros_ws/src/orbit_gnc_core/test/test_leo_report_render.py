"""report.md of `orbit-gnc experiment leo` renders in a GFM parser (issue 12).

One shortened run of the real experiment (9,600 s per run, the sample-time sweep included, so
every figure is drawn; a 4-point LP frontier), written by the real ``write_outputs``; then report.md is parsed with
markdown-it-py (CommonMark + GFM tables) and checked: every table the writer declares is
there and every row has one cell per header cell, no Python repr leaks into the text, every
claim carries exactly one verdict word, every column of the run tables is explained, and every
embedded figure exists and has a caption.
"""
import re

import numpy as np
import pytest
from markdown_it import MarkdownIt

from orbit_gnc_core.experiments import leo_figures, leo_report
from orbit_gnc_core.experiments.leo import run_experiment, write_outputs
from orbit_gnc_core.experiments.markdown import VERDICTS
from orbit_gnc_core.scenario import deep_merge, load_scenario

VERDICT_RE = re.compile('|'.join(sorted((re.escape(v) for v in VERDICTS), key=len, reverse=True)))
UNESCAPED_PIPE = re.compile(r'(?<!\\)\|')


@pytest.fixture(scope='module')
def report(tmp_path_factory):
    sc = deep_merge(load_scenario('leo_mpc'), {'simulation': {'duration_s': 9600.0}})
    out = tmp_path_factory.mktemp('leo_report')
    res = run_experiment(sc, sweep=True, progress=False, frontier_points=4)   # a coarse frontier: faster
    figures = write_outputs(out, sc, res)
    text = (out / 'report.md').read_text()
    return {'sc': sc, 'results': res, 'figures': figures, 'out': out, 'text': text,
            'tokens': MarkdownIt('commonmark').enable('table').parse(text)}


def _tables(tokens):
    """[(header cells, [body row cell counts], source line range)] of every parsed table."""
    tables, current, row, section = [], None, 0, None
    for tok in tokens:
        if tok.type == 'table_open':
            current = {'header': 0, 'rows': [], 'map': tok.map}
        elif tok.type == 'thead_open':
            section = 'head'
        elif tok.type == 'tbody_open':
            section = 'body'
        elif tok.type == 'tr_open':
            row = 0
        elif tok.type in ('th_open', 'td_open'):
            row += 1
        elif tok.type == 'tr_close':
            if section == 'head':
                current['header'] = row
            else:
                current['rows'].append(row)
        elif tok.type == 'table_close':
            tables.append(current)
            current = None
    return tables


def _source_cells(line):
    """Cells of one source table line: split on unescaped pipes, without the outer ones."""
    parts = UNESCAPED_PIPE.split(line.strip())
    return len(parts) - 2 if line.strip().startswith('|') and line.strip().endswith('|') else len(parts)


def test_every_declared_table_parses_with_one_cell_per_column(report):
    text, n_declared = leo_report.build(report['results'], report['figures'])
    assert text == report['text']                      # the file is what the writer builds
    tables = _tables(report['tokens'])
    assert n_declared >= 8
    assert len(tables) >= n_declared
    lines = report['text'].split('\n')
    for t in tables:
        assert t['header'] >= 2 and t['rows'], t
        assert all(n == t['header'] for n in t['rows']), t
        start, end = t['map']
        for line in lines[start:end]:
            if set(line.replace('|', '').strip()) <= set('-: '):
                continue                               # the delimiter row
            assert _source_cells(line) == t['header'], line


def test_no_python_repr_in_the_text(report):
    text = report['text']
    for bad in ('None', "['", "{'", '[0.', '[1', 'np.float', 'settles in never'):
        assert bad not in text, bad
    assert not re.search(r'\b(nan|inf|True|False|never s)\b', text)


def test_every_claim_has_exactly_one_verdict(report):
    claims = leo_report.claims(report['results'], report['figures'])
    assert len(claims) == 7
    section = report['text'].split('## Claims', 1)[1].split('\n## ', 1)[0]
    lines = [ln for ln in section.split('\n') if re.match(r'\d+\. ', ln)]
    assert len(lines) == len(claims)
    for line, claim in zip(lines, claims):
        found = VERDICT_RE.findall(line)
        assert found == [claim.verdict], line
        assert re.search(r'\d', claim.evidence), line  # the numbers behind it
    verdicts = [c.verdict for c in claims]
    assert verdicts[0] == 'does not hold' and verdicts[3] == 'holds'


def test_every_column_of_the_run_tables_is_explained(report):
    for headers, legend in ((leo_report.FUEL_HEADERS, leo_report.FUEL_LEGEND),
                            (leo_report.CONSTRAINT_HEADERS, leo_report._constraint_legend(report['results']))):
        for h in headers[1:]:
            assert re.sub(r' \[.*\]$', '', h) in legend, h
    assert 'station keeping' in leo_report.FUEL_LEGEND['keep']
    assert '- **keep**: station keeping' in report['text']


def test_every_figure_is_embedded_with_a_caption_and_exists(report):
    out, tokens = report['out'], report['tokens']
    images = [c for tok in tokens if tok.type == 'inline' for c in (tok.children or []) if c.type == 'image']
    sources = [img.attrGet('src') for img in images]
    assert len(sources) == len(report['figures']) >= 13
    for src in sources:
        assert (out / src).is_file(), src
    assert sorted(sources) == sorted(p.name for p in out.glob('*.png'))   # every PNG written is embedded
    for k, fig in enumerate(report['figures'].values(), 1):
        assert f'*Figure {k}. ' in report['text'] or fig['caption'] in report['text']
        assert fig['caption'] and 'None' not in fig['caption']


def test_cumulative_delta_v_ends_at_the_runs_delta_v(report):
    res, sc = report['results'], report['sc']
    for name in ('mpc', 'mpc_fuel', 'lqr'):
        run, traj = res['runs'][name], res['_traj'][name]
        dv = leo_figures.cumulative_delta_v_m_s(traj, sc['spacecraft']['mass_kg'], run['control_dt_s'])
        assert np.all(np.diff(dv) >= 0)
        assert dv[-1] == pytest.approx(run['delta_v_m_s'], rel=1e-12)


def test_manoeuvre_window_covers_the_settling(report):
    res = report['results']
    w = leo_figures.manoeuvre_window_s(res, res['_traj'])
    assert res['runs']['mpc']['settle_time_s'] < w <= 9600.0


def test_the_stable_mpc_is_on_the_frontier_and_through_every_disturbance_case(report):
    """Issue 11: every controller on the frontier, and report.md holds every disturbance case of
    the stable MPC, next to the paper's MPC."""
    from orbit_gnc_core.experiments import leo_robustness
    res, text = report['results'], report['text']
    for name in ('mpc_stable', 'mpc_stable_np20_nc8', 'mpc_stable_np40_nc10', 'mpc_stable_np80_nc20'):
        run = res['runs'][name]
        assert run['settle_time_s'] is not None and run['fuel_ratio'] is not None, name
        assert f'`{name}`' in text
    rob = res['robustness']
    assert set(rob['cases']) == {'mpc', 'mpc_stable', 'mpc_fuel_eq17_peak'}
    assert rob['kinds'] == {'mpc': 'mpc', 'mpc_stable': 'mpc', 'mpc_fuel_eq17_peak': 'mpc_fuel'}
    expected = list(leo_robustness.disturbance_cases(report['sc']))
    for name, rows in rob['cases'].items():
        assert [r['case'] for r in rows] == expected, name
    assert all(r['converged'] for r in rob['cases']['mpc_stable'])
    assert all(r['converged'] for r in rob['cases']['mpc_fuel_eq17_peak'])
    assert not all(r['converged'] for r in rob['cases']['mpc'])    # a lost first command knocks it over
    section = text.split('## The stable MPC under disturbances')[1].split('\n## ')[0]
    for case in expected:      # once in the paper / stable table, once in the fuel MPC's
        assert section.count(f'| `{case}` |') == 2, case
    # The nominal case is the frontier's run: the same scenario through the same loop.
    nominal, run = rob['cases']['mpc_stable'][0], res['runs']['mpc_stable']
    assert nominal['settle_time_s'] == run['settle_time_s']
    assert nominal['delta_v_m_s'] == pytest.approx(run['delta_v_m_s'], rel=1e-9)
    assert set(rob['violation_over_time']) == {'mpc', 'mpc_stable', 'mpc_fuel_eq17_peak'}
    # the peak-priced fuel MPC's nominal case is its experiment run too
    nominal, run = rob['cases']['mpc_fuel_eq17_peak'][0], res['runs']['mpc_fuel_eq17_peak']
    assert nominal['settle_time_s'] == run['settle_time_s']
    assert nominal['max_violation_m'] == pytest.approx(run['eq17_violation_m'], rel=1e-9)


def test_a_position_figure_of_diverged_runs_only_is_drawn(report, tmp_path):
    # `experiment leo --dt 10` crashed drawing fig 4: the paper's MPC diverges there, and the
    # figure's first column (the bounded runs) was drawn from an empty list.
    res = report['results']
    traj = res['_traj']
    assert leo_figures._diverged(res['runs']['mpc_dt10'], traj['mpc_dt10'])
    fig = leo_figures._position_figure(tmp_path / 'div.png', 'diverged only', ['mpc_dt10'], traj, res,
                                       report['sc'], 3600.0, 'The paper\'s MPC at 10 s.')
    assert (tmp_path / 'div.png').stat().st_size > 0
    assert fig['file'] == 'div.png' and fig['caption'].startswith("The paper's MPC at 10 s.")
