"""``orbit-gnc report``: one self-contained HTML file of a bag or an experiment, checked on real
runs and in a real headless browser.

The bags come from short graph runs (leo_mpc, the four-chaser leo_formation, geo_approach with
its attitude and torque topics), the results from short in-process experiments. The file is
read as text (every topic and run present, a unit on every axis, nothing fetched from outside,
the numbers those of the project's metrics) and then loaded in Chromium driven over the
DevTools protocol (``websocket-client``): no console error or exception, no request leaving
the file, every plot drawn (its SVG and one trace group per trace), a legend click hides a
trace, a hover shows values, a drag zooms and the linked time axes follow; a screenshot is
kept under the test's tmp_path. Without Chromium (``scripts/install_chromium.sh`` installs it
from the distribution's packages) the browser tests are skipped, saying so.
"""
import base64
import json
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from orbit_gnc.cli.main import main

CHROMIUM = next((p for p in map(shutil.which, ('chromium', 'chromium-browser', 'google-chrome')) if p), None)
NO_BROWSER = ('no Chromium on this machine: scripts/install_chromium.sh installs it with apt-get '
              '(it needs root and the Debian/Ubuntu package archive)')
SPECS_RE = re.compile(r'<script type="application/json" id="orbit-report-plots">(.*?)</script>', re.S)


# ------------------------------------------------------------------------------ inputs
@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    """name -> bag folder of a short lockstep graph run."""
    from orbit_gnc.graph.bringup import RunOptions, run_graph
    from orbit_gnc.graph.testing import private_domain

    tmp = tmp_path_factory.mktemp('report_bags')
    out = {}
    with private_domain() as d:
        for name, duration in (('leo_mpc', 600.0), ('leo_formation', 600.0), ('geo_approach', 120.0)):
            res = run_graph(RunOptions(name, duration, domain_id=d, bag=str(tmp / name),
                                       run_dir=str(tmp / f'{name}_run'), timeout_s=240))
            assert res.returncode == 0, f'{name}: {res.degraded} {res.events} (logs: {res.run_dir}/logs)'
            out[name] = tmp / name
    return out


@pytest.fixture(scope='module')
def experiments(tmp_path_factory):
    """name -> folder of a short in-process experiment (results.json, report.md, figures)."""
    tmp = tmp_path_factory.mktemp('report_experiments')
    assert main(['experiment', 'leo', '--out', str(tmp / 'leo'), '--duration', '600', '--no-sweep',
                 '--quiet']) == 0
    assert main(['experiment', 'geo', '--out', str(tmp / 'geo'), '--duration-per-m', '300',
                 '--duration-per-km', '300', '--no-figures']) == 0
    return {'leo': tmp / 'leo', 'geo': tmp / 'geo'}


def _report(source, out: Path, capsys, *extra) -> tuple[str, list]:
    assert main(['report', str(source), '--out', str(out), *extra]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith(f'wrote {out} (') and ' plots, ' in printed
    html = out.read_text(encoding='utf-8')
    return html, json.loads(SPECS_RE.search(html).group(1))


def _values(arr) -> np.ndarray:
    """A plotly.js typed array (or a plain list) as numbers."""
    if isinstance(arr, dict):
        return np.frombuffer(base64.b64decode(arr['bdata']), dtype='<f8')
    return np.asarray(arr, float)


def _title(spec) -> str:
    return spec['layout']['title']['text']


def _without_bundle(html: str) -> str:
    """The page less the inline plotly.js bundle (whose code holds tag-like strings)."""
    return re.sub(r'<script>/\* plotly\.js .*?</script>', '', html, count=1, flags=re.S)


def _assert_self_contained_with_units(html: str, specs: list):
    from plotly.offline import get_plotlyjs_version

    assert f'plotly.js {get_plotlyjs_version()}' in html
    assert 'Plotly.newPlot' in html
    # nothing leaves the file: no script/link/img source other than data: or an anchor (outside
    # the bundle's own code, which builds such strings); the browser test watches the requests
    page = _without_bundle(html)
    assert len(page) < len(html) - 1_000_000
    assert not re.search(r'<script[^>]+src=', page) and not re.search(r'<link[^>]+href=', page)
    assert not re.findall(r'(?:src|href)="(?!#|data:)', page)
    assert html.count('<div class="plot" id=') == len(specs) > 0
    for s in specs:
        for axis in ('xaxis', 'yaxis'):
            label = s['layout'][axis]['title']['text']
            assert re.search(r'\[[^\]]+\]', label), f'{_title(s)}: {axis} title {label!r} has no unit'


# ------------------------------------------------------------------------------ file checks
@pytest.mark.ros
def test_bag_report_has_every_topic_metrics_and_scenario(bags, tmp_path, capsys):
    from orbit_gnc.analysis.bag_metrics import bag_metrics
    from orbit_gnc.bag.io.bag_reader import open_bag
    from orbit_gnc.report.page import slug
    from orbit_gnc.report.units import fmt_value

    html, specs = _report(bags['leo_mpc'], tmp_path / 'leo.html', capsys)
    _assert_self_contained_with_units(html, specs)
    bag = open_bag(bags['leo_mpc'])
    for topic in bag.topics:
        assert f'id="topic-{slug(topic)}"' in html, topic
    titles = [_title(s) for s in specs]
    for topic, group in (('/orbit/relative_state', 'position'), ('/orbit/relative_state', 'velocity'),
                         ('/orbit/thrust_cmd', 'force'), ('/orbit/chaser_eci', 'position')):
        assert f'{topic}: {group}' in titles
    assert 'simulated time against recording time' in titles   # /clock
    assert 'orbit_mpc_node: controller' in html                # /diagnostics
    assert 'subscribed to' in html                             # /rosout as a table
    # the metrics are bag metrics' own, with units
    m = bag_metrics(bag)
    for key in ('peak_force_N', 'delta_v_m_s', 'final_position_error_m'):
        assert f'<td>{fmt_value(key, m[key])}</td>' in html, key
    # cumulative delta-v ends at the metric; thrust drawn with its 0.2 N limit
    dv = next(s for s in specs if _title(s) == 'cumulative Δv')
    assert _values(dv['data'][0]['y'])[-1] == pytest.approx(m['delta_v_m_s'], rel=1e-12)
    thrust = next(s for s in specs if _title(s).startswith('commanded thrust per axis'))
    assert [t['name'] for t in thrust['data'][:3]] == ['x radial', 'y along-track', 'z cross-track']
    assert {tuple(t['y']) for t in thrust['data'][3:]} == {(0.2, 0.2), (-0.2, -0.2)}
    # the scenario stored in the bag
    assert 'orbit_gnc_scenario' in html and 'max_force_N' in html


@pytest.mark.ros
def test_formation_report_has_every_spacecraft(bags, tmp_path, capsys):
    html, specs = _report(bags['leo_formation'], tmp_path / 'formation.html', capsys)
    _assert_self_contained_with_units(html, specs)
    sats = ('sat1', 'sat2', 'sat3', 'sat4')
    for sat in sats:
        assert f'id="sc-{sat}"' in html
        assert f'id="topic-{sat}-orbit-relative-state"' in html
    assert '<th>metric</th>' + ''.join(f'<th>{s}</th>' for s in sats) in html
    both = next(s for s in specs if _title(s).startswith('|Δr| of every spacecraft'))
    assert [t['name'] for t in both['data'][:4]] == list(sats)
    assert sum(_title(s) == 'cumulative Δv' for s in specs) == 4


@pytest.mark.ros
def test_geo_bag_report_draws_attitude_and_torque(bags, tmp_path, capsys):
    from orbit_gnc_core.geo.scenario import load_geo_scenario

    html, specs = _report(bags['geo_approach'], tmp_path / 'geo.html', capsys)
    _assert_self_contained_with_units(html, specs)
    titles = [_title(s) for s in specs]
    for t in ('/orbit/attitude: orientation', '/orbit/attitude: angular rate', '/orbit/torque_cmd: torque',
              'body rate ω_BI (body axes)', 'attitude error: principal angle to R'):
        assert t in titles, t
    # 3-2-1 angles w.r.t. the orbital frame start at the scenario's calm case (table 4)
    eul = next(s for s in specs if _title(s).startswith('attitude w.r.t. orbital frame R'))
    calm = load_geo_scenario('geo_approach')['initial_attitude']['calm']['euler_deg']
    assert [_values(t['y'])[0] for t in eul['data'][:3]] == pytest.approx(calm, abs=1e-9)
    torque = next(s for s in specs if _title(s).startswith('commanded torque per axis'))
    assert torque['layout']['yaxis']['title']['text'] == 'torque [N m] (body)'
    assert ('No bag metrics' in html) != ('class="data metrics"' in html)   # a note, or the table


def test_experiment_report_has_every_run_and_claims(experiments, tmp_path, capsys):
    from orbit_gnc.report.experiment_report import find_claims

    for name, folder in experiments.items():
        html, specs = _report(folder, tmp_path / f'{name}.html', capsys)
        _assert_self_contained_with_units(html, specs)
        res = json.loads((folder / 'results.json').read_text())
        for run in res['runs']:
            assert f'<td>{run}</td>' in html, run
        bars = [s for s in specs if s['data'] and s['data'][0]['type'] == 'bar']
        assert bars and all(len(s['data'][0]['y']) == len(res['runs']) for s in bars)
        claims = find_claims(res)
        if claims:   # the verdict of every claim results.json holds
            assert html.count('class="verdict ') >= sum(bool(v) for _, _, v, _ in claims)
        else:
            assert 'results.json holds no claim verdicts' in html
        assert 'report.md as the experiment wrote it' in html
    leo = _without_bundle((tmp_path / 'leo.html').read_text())
    assert leo.count('src="data:image/png;base64,') == len(list(experiments['leo'].glob('*.png'))) > 0


def test_claims_are_read_in_every_shape():
    from orbit_gnc.report.experiment_report import find_claims

    listed = {'claims': [{'id': 'C1', 'claim': 'MPC settles in 300 s', 'verdict': 'does not hold',
                          'detail': 'settles in 3,420 s'},
                         {'claim': 'drifts without control', 'holds': True}]}
    assert find_claims(listed) == [('', 'C1: MPC settles in 300 s', 'does not hold', 'settles in 3,420 s'),
                                   ('', 'drifts without control', 'holds', '')]
    grouped = {'claims': {'per_m / paper': {'C1 tumbling': 'NOT REPRODUCED: diverges instead of '
                                                           'approaching later than the calm start'}}}
    assert find_claims(grouped) == [('per_m / paper', 'C1 tumbling', 'NOT REPRODUCED',
                                     'diverges instead of approaching later than the calm start')]
    assert find_claims({'runs': {}}) == []
    from orbit_gnc.report.page import badge
    colours = {v: badge(v).text.split('"')[1].split()[-1] for v in (
        'REPRODUCED', 'holds', 'NOT REPRODUCED', 'does not hold', 'PARTLY (longer, not more out of plane)',
        'NOT TESTABLE (diverged)', 'measured 0.2 N')}
    assert colours == {'REPRODUCED': 'v-yes', 'holds': 'v-yes', 'NOT REPRODUCED': 'v-no',
                       'does not hold': 'v-no', 'PARTLY (longer, not more out of plane)': 'v-part',
                       'NOT TESTABLE (diverged)': 'v-na', 'measured 0.2 N': 'v-na'}


@pytest.mark.parametrize('args, text', [
    (['/nonexistent/bag'], 'BAG_OR_RESULTS=/nonexistent/bag is invalid: no such file or folder'),
    (['{tmp}'], 'BAG_OR_RESULTS={tmp} is invalid: the folder holds neither a bag (metadata.yaml or '
                '*.mcap) nor results.json (orbit-gnc experiment ... --out DIR)'),
    (['{tmp}/results.json'], 'BAG_OR_RESULTS={tmp}/results.json is invalid: not JSON (line 1)'),
    (['{tmp}/x.mcap'], 'BAG_OR_RESULTS={tmp}/x.mcap is invalid: {tmp}/x.mcap: not an MCAP file (bad magic)'),
    (['{tmp}/results.json', '--max-points', '3'], '--max-points=3 is invalid: allowed >= 100'),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, text):
    sub = tmp_path / 'in'
    sub.mkdir()
    if '/results.json' in args[0]:
        (sub / 'results.json').write_text('{not json')
    if args[0].endswith('x.mcap'):
        (sub / 'x.mcap').write_bytes(b'not an mcap file at all')
    args = [a.replace('{tmp}', str(sub)) for a in args]
    assert main(['report', *args, '--out', str(tmp_path / 'r.html')]) == 2
    err = capsys.readouterr().err
    assert err == f"orbit-gnc report: {text.replace('{tmp}', str(sub))}\n"
    assert not (tmp_path / 'r.html').exists()


def test_out_must_be_a_file(tmp_path, capsys):
    (tmp_path / 'results.json').write_text(json.dumps({'runs': {'a': {'peak_force_N': 1.0}}}))
    assert main(['report', str(tmp_path), '--out', str(tmp_path)]) == 2
    assert capsys.readouterr().err == f'orbit-gnc report: --out={tmp_path} is invalid: is a folder, allowed a file path\n'


def test_help_names_both_inputs(capsys):
    with pytest.raises(SystemExit) as exc:
        main(['report', '--help'])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith('usage: orbit-gnc report') and 'BAG_OR_RESULTS' in out
    assert 'results.json' in out and 'rosbag2 folder' in out and '--out FILE' in out


def test_long_series_keep_their_extremes():
    from orbit_gnc.report.specs import decimate

    x = np.arange(100_000, dtype=float)
    y = np.sin(x / 500.0)
    y[54_321] = 7.0
    xs, ys, cut = decimate(x, y, 1000)
    assert cut and len(xs) <= 1000 and xs[0] == 0 and xs[-1] == x[-1]
    assert ys.max() == 7.0 and xs[np.argmax(ys)] == 54_321 and ys.min() == pytest.approx(-1.0, abs=1e-4)


# ------------------------------------------------------------------------------ the browser
class DevTools:
    """Headless Chromium and one page, driven over the DevTools protocol."""

    def __init__(self, width=1400, height=2400):
        websocket = pytest.importorskip('websocket', reason='websocket-client (requirements.txt) missing')
        self.tmp = tempfile.mkdtemp(prefix='orbit_gnc_chromium_')
        self.proc = subprocess.Popen(
            [CHROMIUM, '--headless', '--disable-gpu', '--no-sandbox', '--no-first-run',
             '--no-default-browser-check', '--disable-extensions', '--disable-background-networking',
             '--remote-debugging-port=0', '--remote-allow-origins=*', f'--user-data-dir={self.tmp}',
             f'--window-size={width},{height}', 'about:blank'],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = Path(self.tmp) / 'DevToolsActivePort'
        deadline = time.monotonic() + 60
        while not (port_file.exists() and port_file.read_text().strip()):
            assert self.proc.poll() is None and time.monotonic() < deadline, 'Chromium did not start'
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])
        targets = json.loads(urllib.request.urlopen(f'http://127.0.0.1:{port}/json/list', timeout=30).read())
        url = next(t['webSocketDebuggerUrl'] for t in targets if t['type'] == 'page')
        self.ws = websocket.create_connection(url, timeout=120, suppress_origin=True)
        self.n, self.events = 0, []
        for domain in ('Page', 'Runtime', 'Log', 'Network'):
            self.send(f'{domain}.enable')
        self.send('Emulation.setDeviceMetricsOverride', width=width, height=height, deviceScaleFactor=1,
                  mobile=False)

    def send(self, method, **params):
        self.n += 1
        self.ws.send(json.dumps({'id': self.n, 'method': method, 'params': params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get('id') == self.n:
                assert 'error' not in msg, f'{method}: {msg["error"]}'
                return msg.get('result', {})
            self.events.append(msg)

    def wait_for(self, expr: str, timeout_s=120.0):
        deadline = time.monotonic() + timeout_s
        while not self.eval(expr):
            assert time.monotonic() < deadline, f'page never satisfied {expr}'
            time.sleep(0.1)

    def eval(self, expr: str):
        r = self.send('Runtime.evaluate', expression=expr, returnByValue=True, awaitPromise=True)
        assert 'exceptionDetails' not in r, r['exceptionDetails']
        return r['result'].get('value')

    def mouse(self, kind, x, y, buttons=0):
        self.send('Input.dispatchMouseEvent', type=kind, x=x, y=y, button='left' if kind != 'mouseMoved'
                  else 'none', buttons=buttons, clickCount=1)

    def rect(self, selector: str) -> dict:
        return json.loads(self.eval(f'(() => {{ const e = document.querySelector({json.dumps(selector)}); '
                                    'e.scrollIntoView({block: "center"}); const r = e.getBoundingClientRect();'
                                    ' return JSON.stringify({x: r.x, y: r.y, w: r.width, h: r.height}); })()'))

    def problems(self) -> list[str]:
        out = []
        for e in self.events:
            m, p = e.get('method'), e.get('params', {})
            if m == 'Runtime.consoleAPICalled' and p.get('type') in ('error', 'assert', 'warning'):
                out.append(f"console.{p['type']}: " + ' '.join(str(a.get('value', a.get('description')))
                                                               for a in p.get('args', [])))
            elif m == 'Runtime.exceptionThrown':
                out.append('exception: ' + json.dumps(p['exceptionDetails'])[:500])
            elif m == 'Log.entryAdded' and p['entry']['level'] in ('error', 'warning'):
                out.append(f"log {p['entry']['level']}: {p['entry']['text']}")
            elif m == 'Network.requestWillBeSent' and not p['request']['url'].startswith(('file:', 'data:')):
                out.append(f"request: {p['request']['url']}")
        return out

    def close(self):
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            shutil.rmtree(self.tmp, ignore_errors=True)


COUNT_PLOTS = '''JSON.stringify(Array.from(document.querySelectorAll('div.plot')).map(d => ({
  id: d.id, traces: +d.dataset.traces, svg: d.querySelectorAll('svg.main-svg').length,
  drawn: d.querySelectorAll('g.trace').length, plotly: d.classList.contains('js-plotly-plot')})))'''


def _load_in_browser(path: Path, shot: Path) -> tuple[DevTools, list]:
    if CHROMIUM is None:
        pytest.skip(NO_BROWSER)
    b = DevTools()
    b.send('Page.navigate', url=path.resolve().as_uri())
    b.wait_for('document.readyState === "complete"')
    b.wait_for('!!(window.__orbitReport && window.__orbitReport.done)')
    state = b.eval('JSON.stringify(window.__orbitReport)')
    plots = json.loads(b.eval(COUNT_PLOTS))
    shot.write_bytes(base64.b64decode(b.send('Page.captureScreenshot', format='png')['data']))
    st = json.loads(state)
    assert st['failed'] == [] and st['drawn'] == st['plots'] == len(plots) > 0, st
    for p in plots:   # every plot drew its SVG and one trace group per trace
        assert p['plotly'] and p['svg'] >= 1 and p['drawn'] == p['traces'] > 0, p
    assert shot.stat().st_size > 20_000 and shot.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    return b, plots


@pytest.mark.ros
@pytest.mark.parametrize('name', ['leo_mpc', 'leo_formation', 'geo_approach'])
def test_bag_report_renders_in_chromium(bags, tmp_path, capsys, name):
    _report(bags[name], tmp_path / f'{name}.html', capsys)
    b, _ = _load_in_browser(tmp_path / f'{name}.html', tmp_path / f'{name}.png')
    try:
        assert b.problems() == []
    finally:
        b.close()


@pytest.mark.parametrize('name', ['leo', 'geo'])
def test_experiment_report_renders_in_chromium(experiments, tmp_path, capsys, name):
    _report(experiments[name], tmp_path / f'{name}.html', capsys)
    b, _ = _load_in_browser(tmp_path / f'{name}.html', tmp_path / f'{name}.png')
    try:
        assert b.problems() == []
    finally:
        b.close()


@pytest.mark.ros
def test_plots_toggle_hover_and_zoom_together(bags, tmp_path, capsys):
    """Real input events: a legend click hides one axis; a hover shows values with units; a drag
    zooms one time axis and every linked time axis follows."""
    _report(bags['leo_mpc'], tmp_path / 'leo.html', capsys)
    b, plots = _load_in_browser(tmp_path / 'leo.html', tmp_path / 'leo_interaction.png')
    try:
        first = plots[0]['id']          # relative position per axis: x, y, z, limits
        r = b.rect(f'#{first} g.legend g.traces')
        b.mouse('mousePressed', r['x'] + r['w'] / 2, r['y'] + r['h'] / 2, 1)
        b.mouse('mouseReleased', r['x'] + r['w'] / 2, r['y'] + r['h'] / 2)
        b.wait_for(f'document.getElementById("{first}")._fullData[0].visible === "legendonly"', 10)
        assert b.eval(f'document.getElementById("{first}")._fullData[1].visible') is True

        second = plots[1]['id']
        r = b.rect(f'#{second} .nsewdrag')
        b.mouse('mouseMoved', r['x'] + r['w'] * 0.5, r['y'] + r['h'] * 0.5)
        b.wait_for(f'document.querySelector("#{second} .hoverlayer").textContent.length > 0', 10)
        assert ' m' in b.eval(f'document.querySelector("#{second} .hoverlayer").textContent')

        x0, x1, y = r['x'] + r['w'] * 0.3, r['x'] + r['w'] * 0.6, r['y'] + r['h'] * 0.5
        b.mouse('mousePressed', x0, y, 1)
        for k in range(1, 11):
            b.mouse('mouseMoved', x0 + (x1 - x0) * k / 10, y, 1)
        b.mouse('mouseReleased', x1, y)
        b.wait_for(f'document.getElementById("{second}").layout.xaxis.autorange === false', 10)
        zoomed = b.eval(f'document.getElementById("{second}").layout.xaxis.range')
        span = 600.0                     # the run's 600 s
        assert 0.2 * span < zoomed[0] < zoomed[1] < 0.75 * span
        b.wait_for(f'JSON.stringify(document.getElementById("{first}").layout.xaxis.range) === '
                   f'JSON.stringify({json.dumps(zoomed)})', 10)
        assert b.problems() == []
    finally:
        b.close()
