"""Step-trace marks merge across processes into critical-path segments."""
import json

from orbit_gnc.ros.trace import StepTrace, segments


def test_segments_from_two_mark_files(tmp_path, monkeypatch):
    plant, ctrl = [], []
    for k in range(60):
        t = k * 1.0e-3  # one step per ms: 100 us per segment below
        plant += [('state_publish', t), ('state_sent', t + 1e-4)]
        ctrl += [('state_in', t + 2e-4), ('command_publish', t + 3e-4), ('command_sent', t + 4e-4)]
        plant += [('command_in', t + 5e-4), ('step_start', t + 6e-4)]
    (tmp_path / 'p.json').write_text(json.dumps(plant))
    (tmp_path / 'c.json').write_text(json.dumps(ctrl))
    seg = segments(tmp_path / 'p.json', tmp_path / 'c.json', skip=5)
    assert round(seg['state_publish -> state_sent']) == 100 and round(seg['step period']) == 1000
    assert round(seg['step_start -> next_state_publish']) == 400

    monkeypatch.setenv('ORBIT_GNC_TRACE_DIR', str(tmp_path))
    tr = StepTrace('node_x')
    tr.mark('state_in')
    tr.dump()
    assert json.loads((tmp_path / 'node_x.json').read_text())[0][0] == 'state_in'
    monkeypatch.delenv('ORBIT_GNC_TRACE_DIR')
    off = StepTrace('node_y')
    off.mark('state_in')
    off.dump()
    assert off.marks == [] and not (tmp_path / 'node_y.json').exists()
