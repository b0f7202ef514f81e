"""Fault campaign against the real node graph (issue 9): inject a fault, judge what the graph did.

Every cell starts ``orbit-gnc launch ... --json --run-dir D`` as a subprocess (or the bag tools),
injects one fault with real signals / real DDS publishers / real files, and judges itself: the
exit code it expects, whether the run survived (completed to its end with a result), what was lost,
and that no node log under ``D/logs`` holds a Python traceback. Nothing is mocked.

Run:  .venv/bin/python bench/fault_matrix.py                      (every cell, soak 1,000,000 steps)
      .venv/bin/python bench/fault_matrix.py --soak-steps 50000 --out docs/fault_table.md
      .venv/bin/python bench/fault_matrix.py --list
      .venv/bin/python bench/fault_matrix.py --only ctrl_kill    (one cell; repeatable)

Prints a markdown table (fault, survived, messages lost, exit code, expected exit code, as
expected, note); exits 1 if any cell is not as expected. ``full_disk`` mounts a 2 MiB tmpfs
(needs root; unmounted afterwards). Run the cells one at a time on a shared machine: several
cells measure timing-sensitive behaviour (real-time mode, a stopped recorder).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import random
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from orbit_gnc.graph.domain import pick_free_domain_id
from orbit_gnc.graph.testing import pids_with

BIN = Path(sys.executable).parent
ORBIT = str(BIN / 'orbit-gnc')
PLANT, CTRL, REC = 'orbit_sim_node', 'orbit_mpc_node', 'mcap_recorder_node'
DT = 60.0  # control step of the LEO scenarios [s]
EXIT_INTERRUPTED = 130


# --------------------------------------------------------------------------------------------
# helpers
@dataclass
class Row:
    fault: str
    survived: str = '-'
    lost: str = '-'
    rc: str = '-'
    expected: str = '-'
    note: str = ''
    ok: bool = True
    problems: list = field(default_factory=list)

    def fail(self, why: str) -> None:
        self.ok = False
        self.problems.append(why)


@dataclass
class Launch:
    proc: subprocess.Popen
    run_dir: Path
    out: Path
    err: Path
    t0: float = field(default_factory=time.monotonic)

    def wait(self, timeout_s: float = 300.0) -> int:
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            return -9

    @property
    def summary(self) -> dict | None:
        try:
            return json.loads(self.out.read_text())
        except (OSError, ValueError):
            return None

    @property
    def stderr(self) -> str:
        return self.err.read_text(errors='replace') if self.err.exists() else ''


class Ctx:
    """Per-cell scratch space and the options of the whole matrix."""

    def __init__(self, root: Path, name: str, opts):
        self.dir = root / name
        self.dir.mkdir(parents=True, exist_ok=True)
        self.opts = opts
        self.launches: list[Launch] = []
        self.rng = random.Random(opts.seed)

    def launch(self, scenario: str, *args, tag: str = 'run', env: dict | None = None) -> Launch:
        run_dir = self.dir / tag
        out, err = self.dir / f'{tag}.stdout', self.dir / f'{tag}.stderr'
        cmd = [ORBIT, 'launch', scenario, *map(str, args), '--run-dir', str(run_dir), '--json']
        with open(out, 'wb') as fo, open(err, 'wb') as fe:
            proc = subprocess.Popen(cmd, stdout=fo, stderr=fe, stdin=subprocess.DEVNULL,
                                    start_new_session=True, env=env)
        la = Launch(proc, run_dir, out, err)
        self.launches.append(la)
        return la

    def cleanup(self) -> None:
        """Leave nothing behind, whatever the cell did (only our own processes, by pid)."""
        for la in self.launches:
            if la.proc.poll() is None:
                la.proc.kill()
                la.proc.wait()
            for pid in node_pids(la.run_dir):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)


def node_pids(run_dir: Path, exe: str | None = None) -> list[int]:
    """Live node processes of the run in ``run_dir`` (their -p scenario:=RUN_DIR/... argument)."""
    mine = set(pids_with(f'{run_dir}/'))
    if exe is not None:
        mine &= set(pids_with(f'bin/{exe} '))
    return sorted(mine)


def wait_stepping(la: Launch, timeout_s: float = 60.0) -> bool:
    """True once the plant logs 'graph complete: stepping' (False if the launch ended first)."""
    log = la.run_dir / 'logs' / f'{PLANT}.log'
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if log.exists() and 'graph complete: stepping' in log.read_text(errors='replace'):
            return True
        if la.proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


def wait_for(pred, timeout_s: float, poll_s: float = 0.05):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        v = pred()
        if v:
            return v
        time.sleep(poll_s)
    return pred()


def kill_node(la: Launch, exe: str, sig=signal.SIGKILL) -> int | None:
    pids = node_pids(la.run_dir, exe)
    if len(pids) != 1:
        return None
    os.kill(pids[0], sig)
    return pids[0]


def tracebacks(*dirs_or_files) -> list[str]:
    """Files (node logs, launcher stderr) that hold a Python traceback."""
    bad = []
    for p in dirs_or_files:
        p = Path(p)
        files = sorted(p.glob('*.log')) if p.is_dir() else [p] if p.exists() else []
        for f in files:
            if 'Traceback' in f.read_text(errors='replace'):
                bad.append(f.name)
    return bad


def check_logs(row: Row, la: Launch) -> None:
    bad = tracebacks(la.run_dir / 'logs', la.err)
    if bad:
        row.fail(f"Traceback in {', '.join(bad)}")


def cli(*args, timeout_s: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([ORBIT, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout_s, stdin=subprocess.DEVNULL)


def one_line(text: str) -> bool:
    return len(text.strip().splitlines()) == 1


MISSING_RE = re.compile(r'^\s+(/\S+)\s+\d+ messages, .*?(\d+) missing\)\s*$')


def bag_verify(bag: Path, n_run: int | None = None) -> tuple[int, str, str]:
    """(rc, verdict, what is missing) of ``orbit-gnc bag verify BAG``.

    With ``n_run`` (the steps the plant ran) also the states truly absent from the bag:
    verify takes its step grid from the last recorded /diagnostics, which can be stale.
    """
    p = cli('bag', 'verify', bag)
    verdict, missing = _verify_text(p.stdout, p.stderr)
    if n_run is not None:
        st = re.search(r'^\s+/orbit/relative_state\s+\d+ messages, (\d+) stamps', p.stdout, re.M)
        grid = re.search(r': (\d+) steps of', p.stdout)
        missing += (f'; truly {n_run + 1 - (int(st.group(1)) if st else 0):,} of {n_run + 1:,} '
                    f"states absent (verify's grid: {grid.group(1) if grid else '?'} steps)")
    return p.returncode, verdict, missing


def _verify_text(stdout: str, stderr: str) -> tuple[str, str]:
    lines = stdout.splitlines()
    per_topic = [int(m.group(2)) for ln in lines if (m := MISSING_RE.match(ln))]
    verdict = lines[0].split(': ', 2)[1] if lines and ': ' in lines[0] else stderr.strip()[:80]
    missing = (f'{max(per_topic):,} steps missing ({sum(per_topic):,} stamps over '
               f'{len(per_topic)} topics)' if per_topic else 'nothing missing')
    return verdict, missing


def summary_facts(s: dict | None) -> str:
    if not s:
        return 'no summary'
    return (f"steps {s['steps']}, coast {s['coast_steps']}, lost {s['lost_nodes']}, "
            f"respawns {s['respawns']}, dropped {s['dropped_messages']}, waits {s['publish_waits']}")


def survived(s: dict | None, n_steps: int) -> bool:
    return bool(s) and s.get('steps') == n_steps


def judge_rc(row: Row, rc: int, expected) -> None:
    expected = expected if isinstance(expected, tuple) else (expected,)
    row.rc = str(rc)
    row.expected = ' or '.join(map(str, expected))
    if rc not in expected:
        row.fail(f'rc {rc}, expected {row.expected}')


def load_result(run_dir: Path) -> dict | None:
    from orbit_gnc.ros.trajectory_log import load_result as _load
    path = run_dir / 'result.json'
    return _load(path) if path.exists() else None


# --------------------------------------------------------------------------------------------
# cells 1-4: a controller dies
def _ctrl_kill(ctx: Ctx, respawn: bool, rate: float | None) -> Row:
    if rate is None:
        # ~7 s lockstep at ~2,000 steps/s; after a SIGKILL the plant waits command_timeout_s (5 s),
        # then lost_wait_s per step until DDS drops the dead participant (~20 s), then coasts
        n, delay = 15000, 1.5
        mode = 'lockstep'
    else:
        n, delay = int(30 * rate / DT), 8.0   # 30 s of wall time
        mode = f'--rate {rate:g} ({rate / DT:g} steps/s)'
    row = Row(f"controller SIGKILL, {mode}{', --respawn' if respawn else ''}")
    args = ['--duration', n * DT] + (['--rate', rate] if rate else []) + (['--respawn'] if respawn else [])
    la = ctx.launch('leo_mpc', *args)
    if not wait_stepping(la):
        row.fail('plant never started stepping')
    time.sleep(delay)
    pid = kill_node(la, CTRL)
    if pid is None:
        row.fail('controller process not found')
    rc = la.wait()
    s = la.summary
    ok_run = survived(s, n)
    row.survived = 'yes' if ok_run else 'no'
    judge_rc(row, rc, 3)
    if not ok_run:
        row.fail('run did not complete')
    if s:
        row.lost = f"dropped_messages {s['dropped_messages']} (no bag)"
        res = load_result(la.run_dir) or {}
        row.note = (f"coast_steps {s['coast_steps']}, timeouts {s['controller_timeouts']}, "
                    f"lost_nodes {s['lost_nodes']}, respawns {s['respawns']}, "
                    f"recoveries {res.get('recoveries')}")
        if CTRL not in s['lost_nodes']:
            row.fail('lost_nodes does not name orbit_mpc_node')
        if respawn:
            if s['respawns'] < 1:
                row.fail('no respawn')
            # resumed: a recovery after a timeout, or a respawn quick enough that nothing timed out
            if not (res.get('recoveries', 0) >= 1 or (s['coast_steps'] == 0 and s['controller_timeouts'] == 0)):
                row.fail('control did not resume (recoveries 0)')
            # control resumed: thrust applied (coasting applies none) in the last 10 % of steps
            tail = thrust_at_the_end(res)
            if tail is not None:
                active, n = tail
                row.note += f'; thrust applied in {active} of the last {n} steps'
                if active < n // 2:
                    row.fail('control did not resume (no thrust at the end)')
        elif not s['coast_steps'] > 0:
            row.fail('coast_steps 0 after the controller died')
    check_logs(row, la)
    return row


def thrust_at_the_end(res: dict):
    """(steps with thrust applied, steps) over the last tenth of a run's steps: coasting applies
    none, so this shows whether the controller steered at the end; None without a trajectory."""
    import numpy as np
    u = res.get('u_hill_N')
    if u is None or not len(u):
        return None
    tail = np.asarray(u)[-max(1, len(u) // 10):]
    return int((np.abs(tail).sum(axis=1) > 0).sum()), len(tail)


def cell_ctrl_kill(ctx):
    return _ctrl_kill(ctx, respawn=False, rate=None)


def cell_ctrl_kill_respawn(ctx):
    return _ctrl_kill(ctx, respawn=True, rate=None)


def cell_ctrl_kill_rt(ctx):
    return _ctrl_kill(ctx, respawn=False, rate=6000.0)


def cell_ctrl_kill_rt_respawn(ctx):
    return _ctrl_kill(ctx, respawn=True, rate=6000.0)


# --------------------------------------------------------------------------------------------
# cells 5-6: the recorder dies / stalls
def cell_recorder_kill(ctx: Ctx) -> Row:
    row = Row('recorder SIGKILL mid-run, --bag, lockstep')
    n = 10000   # the plant blocks ~20 s (back-pressure) until DDS drops the dead recorder
    bag = ctx.dir / 'bag'
    la = ctx.launch('leo_mpc', '--duration', n * DT, '--bag', bag)
    if not wait_stepping(la):
        row.fail('plant never started stepping')
    time.sleep(3.0)
    if kill_node(la, REC) is None:
        row.fail('recorder process not found')
    rc = la.wait()
    s = la.summary
    row.survived = 'yes' if survived(s, n) else 'no'
    judge_rc(row, rc, 3)
    if not survived(s, n):
        row.fail('run did not complete')
    info = cli('bag', 'info', bag)
    vrc, verdict, missing = bag_verify(bag, n)
    row.lost = f'bag verify rc {vrc} ({verdict}): {missing}'
    if info.returncode != 0:
        row.fail(f'bag info rc {info.returncode}: {info.stderr.strip()[:100]}')
    recovered = 'recovered after the recorder died' in la.stderr
    row.note = (f"bag recovered by launch: {'yes' if recovered else 'no'}; bag info rc "
                f"{info.returncode}; {summary_facts(s)}")
    if not recovered:
        row.fail('launcher did not recover the bag')
    check_logs(row, la)
    return row


def cell_recorder_stop(ctx: Ctx) -> Row:
    row = Row('recorder SIGSTOP 1 s, SIGCONT, --bag, lockstep')
    n = 20000
    bag = ctx.dir / 'bag'
    la = ctx.launch('leo_mpc', '--duration', n * DT, '--bag', bag)
    if not wait_stepping(la):
        row.fail('plant never started stepping')
    time.sleep(3.0)
    pid = kill_node(la, REC, signal.SIGSTOP)
    if pid is None:
        row.fail('recorder process not found')
    else:
        time.sleep(1.0)
        os.kill(pid, signal.SIGCONT)
    rc = la.wait()
    s = la.summary
    row.survived = 'yes' if survived(s, n) else 'no'
    judge_rc(row, rc, 0)
    if not survived(s, n):
        row.fail('run did not complete')
    vrc, verdict, missing = bag_verify(bag)
    row.lost = f'bag verify rc {vrc} ({verdict}): {missing}'
    if vrc != 0:
        row.fail('bag not complete')
    row.note = f"publish_waits {s['publish_waits'] if s else '?'}; {summary_facts(s)}"
    check_logs(row, la)
    return row


# --------------------------------------------------------------------------------------------
# cells 7-9: the launcher is signalled
def _launch_signal(ctx: Ctx, sig) -> Row:
    name = signal.Signals(sig).name
    row = Row(f'launch {name} mid-run, --bag, lockstep')
    n = 40000
    bag = ctx.dir / 'bag'
    la = ctx.launch('leo_mpc', '--duration', n * DT, '--bag', bag)
    if not wait_stepping(la):
        row.fail('plant never started stepping')
    time.sleep(3.0)
    os.kill(la.proc.pid, sig)
    t_sig = time.monotonic()
    rc = la.wait(60)
    t_exit = time.monotonic() - t_sig
    row.survived = 'n/a (stopped)'
    if sig == signal.SIGKILL:
        judge_rc(row, rc, -9)
        row.expected = '-9 (killed)'
        left = wait_for(lambda: not node_pids(la.run_dir), 10.0)
        gone_s = time.monotonic() - t_sig
        rec = cli('bag', 'recover', bag)
        notes = [f'nodes gone {gone_s:.1f} s after the kill' if left else
                 f'nodes LEFT after 10 s: {node_pids(la.run_dir)}', f'bag recover rc {rec.returncode}']
        if not left:
            row.fail('node processes left after 10 s')
        if rec.returncode != 0:
            row.fail(f'bag recover rc {rec.returncode}: {rec.stderr.strip()[:100]}')
    else:
        judge_rc(row, rc, EXIT_INTERRUPTED)
        at_exit = node_pids(la.run_dir)
        time.sleep(1.0)
        later = node_pids(la.run_dir)
        notes = [f'launch exited {t_exit:.1f} s after the signal',
                 f'nodes left at exit: {at_exit or "none"}']
        if at_exit or later:
            row.fail(f'node processes left: {at_exit or later}')
        if 'interrupted: all nodes stopped' not in la.stderr:
            row.fail("no 'interrupted' line")
    info = cli('bag', 'info', bag)
    vrc, verdict, missing = bag_verify(bag)
    row.lost = f'bag verify rc {vrc} ({verdict}): {missing}'
    notes.append(f'bag info rc {info.returncode}')
    if info.returncode != 0:
        row.fail(f'bag unreadable: {info.stderr.strip()[:100]}')
    if vrc not in (0, 3):
        row.fail(f'bag verify rc {vrc}')
    row.note = '; '.join(notes)
    check_logs(row, la)
    return row


def cell_launch_sigint(ctx):
    return _launch_signal(ctx, signal.SIGINT)


def cell_launch_sigterm(ctx):
    return _launch_signal(ctx, signal.SIGTERM)


def cell_launch_sigkill(ctx):
    return _launch_signal(ctx, signal.SIGKILL)


# --------------------------------------------------------------------------------------------
# cells 10-11: an intruding publisher on /orbit/thrust_cmd
# Steps of an intrusion cell's run: the intruder stays 3-4 s, and the run must outlast it on a
# fast host too (12,000 steps took 2.4 s on one: the run ended before the intruder left).
INTRUSION_STEPS = 48000
INTRUDER = r'''
import sys, time, math, rclpy
from geometry_msgs.msg import WrenchStamped
from orbit_gnc.ros.qos import COMMAND_QOS
mode, seconds = sys.argv[1], float(sys.argv[2])
rclpy.init(domain_id=int(sys.argv[3]))
node = rclpy.create_node('fm_intruder')
pub = node.create_publisher(WrenchStamped, '/orbit/thrust_cmd', COMMAND_QOS)
def msg(fx, frame):
    m = WrenchStamped(); m.header.frame_id = frame; m.wrench.force.x = fx; return m
end = time.monotonic() + 30
while pub.get_subscription_count() < 1 and time.monotonic() < end:
    time.sleep(0.01)
print('matched', pub.get_subscription_count(), 'at', time.time(), flush=True)
samples = ([msg(math.nan, 'hill'), msg(0.1, 'wrong_frame'), b'\x00\x01\x00\x00\xde\xad\xbe\xef\x01']
           if mode == 'bad' else [msg(0.0, 'hill')])
sent, end = 0, time.monotonic() + seconds
while time.monotonic() < end:
    try:
        pub.publish(samples[sent % len(samples)]); sent += 1
    except Exception as exc:
        print('publish failed:', type(exc).__name__, exc, flush=True)
    time.sleep(0.005)
print('sent', sent, flush=True)
node.destroy_node(); rclpy.try_shutdown()
print('left at', time.time(), flush=True)
'''


def _at_rest(ctx: Ctx) -> str:
    """leo_mpc_stable started at rest at the reference (a YAML in the scratch folder). An
    intrusion makes the plant coast for thousands of steps, and the chaser drifts (about 12 km
    from rest: drag on the chaser only). The paper's MPC, resuming there, lowers it into the
    ground (the plant stops the run: rc 1); the stable form converges, and the cell tests the
    refusal, not the paper's controller."""
    path = ctx.dir / 'leo_mpc_stable_at_rest.yaml'
    path.write_text('extends: leo_mpc_stable\nname: leo_mpc_stable_at_rest\ninitial_state_hill:\n'
                    '  position_m: [0.0, 0.0, 0.0]\n  velocity_m_s: [0.0, 0.0, 0.0]\n')
    return str(path)


def _intruder(ctx: Ctx, mode: str, n: int, seconds: float, clean_tag: str | None = None):
    lease = pick_free_domain_id()
    try:
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        env.pop('ROS_DOMAIN_ID', None)
        la = ctx.launch(_at_rest(ctx), '--duration', n * DT, '--domain-id', lease.domain_id)
        ok = wait_stepping(la)
        time.sleep(0.5)
        log = open(ctx.dir / 'intruder.log', 'wb')
        intr = subprocess.Popen([sys.executable, '-c', INTRUDER, mode, str(seconds), str(lease.domain_id)],
                                env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()
        rc = la.wait()
        if intr.poll() is None:
            intr.wait(timeout=60)
    finally:
        lease.release()
    return la, rc, ok, (ctx.dir / 'intruder.log').read_text(errors='replace')


def _judge_intrusion(row: Row, la: Launch, rc: int, ok: bool, n: int, ilog: str) -> dict:
    if not ok:
        row.fail('plant never started stepping')
    s = la.summary
    row.survived = 'yes' if survived(s, n) else 'no'
    judge_rc(row, rc, 3)
    if not survived(s, n):
        row.fail('run did not complete')
    res = load_result(la.run_dir) or {}
    cmds = res.get('commands', {}).get('position', {})
    rej = {k[9:]: v for k, v in cmds.items() if k.startswith('rejected_') and v}
    row.lost = (f"dropped_messages {s['dropped_messages'] if s else '?'} "
                f"(rejected commands {rej or 'none'}; no bag)")
    if not s or 'fm_intruder' not in str(s.get('intruders')):
        row.fail(f"intruders = {s.get('intruders') if s else '?'}: fm_intruder not named")
    if 'Traceback' in ilog:
        row.fail('intruder process failed')
    check_logs(row, la)
    sent = re.search(r'sent (\d+)', ilog)
    row.note = (f"intruders {s.get('intruders') if s else '?'}; intruder sent "
                f"{sent.group(1) if sent else '?'}; coast_steps {s['coast_steps'] if s else '?'}")
    # how long the plant coasted compared with how long the intruder was there (wall clock)
    t_in, t_out = re.search(r'matched \d+ at ([\d.]+)', ilog), re.search(r'left at ([\d.]+)', ilog)
    log = (la.run_dir / 'logs' / f'{PLANT}.log')
    warns = [float(m.group(1)) for m in re.finditer(r'\[WARN\] \[([\d.]+)\] \[orbit_sim_node\]: .*coasting',
                                                    log.read_text(errors='replace'))] if log.exists() else []
    if t_in and t_out:
        t_in, t_out = float(t_in.group(1)), float(t_out.group(1))
        row.note += f'; intruder matched for {t_out - t_in:.1f} s'
        if warns:
            row.note += (f", plant's 'coasting' warnings from {warns[0] - t_in:+.1f} s to "
                         f"{warns[-1] - t_in:+.1f} s after the intruder matched")
    # Control must resume once the intruder has left: thrust (coasting applies none) in the last
    # tenth of the steps. The plant coasts a refused step as soon as the controller's (refused)
    # answer to it arrives, so the controller keeps pace and no backlog of states is answered
    # stale afterwards (before that pacing: about 10,500 stale answers after a 3-4 s intrusion).
    tail = thrust_at_the_end(res)
    if tail is None or tail[0] < tail[1]:
        row.fail(f'control did not resume after the intruder left (thrust at the end: {tail})')
    else:
        row.note += f'; after it left: thrust applied in {tail[0]} of the last {tail[1]} steps'
    stale, coasted = cmds.get('rejected_stale', 0), (s or {}).get('coast_steps', 0)
    row.note += f', {stale} answers refused as stale'
    if stale > max(10, coasted // 10):
        row.fail(f'{stale} answers refused as stale after {coasted} coasted steps: a backlog')
    return res


def cell_bad_commands(ctx: Ctx) -> Row:
    row = Row('intruder publishing NaN / wrong-frame / malformed thrust commands')
    n = INTRUSION_STEPS
    la, rc, ok, ilog = _intruder(ctx, 'bad', n, 4.0)
    _judge_intrusion(row, la, rc, ok, n, ilog)
    return row


def cell_intruder_valid(ctx: Ctx) -> Row:
    import numpy as np
    row = Row('intruder publishing valid stamp-0 thrust commands')
    n = INTRUSION_STEPS
    la, rc, ok, ilog = _intruder(ctx, 'valid', n, 3.0)
    res = _judge_intrusion(row, la, rc, ok, n, ilog)
    clean = ctx.launch(_at_rest(ctx), '--duration', n * DT, tag='clean')
    crc = clean.wait()
    ref = load_result(clean.run_dir)
    if crc != 0 or ref is None:
        why = [ln for ln in clean.stderr.splitlines() if 'DEGRADED' in ln or 'failed' in ln]
        row.fail(f'clean reference run failed (rc {crc}): {why[:1]}')
    elif res.get('x_hill') is not None:
        a, b = np.asarray(res['x_hill']), np.asarray(ref['x_hill'])
        if a.shape == b.shape and np.array_equal(a, b):
            row.note += '; trajectory equals the clean run'
        else:
            diff = np.abs(a - b).max() if a.shape == b.shape else float('nan')
            ua, ub = np.asarray(res['u_hill_N']), np.asarray(ref['u_hill_N'])
            steps_diff = int(np.any(ua != ub, axis=1).sum()) if ua.shape == ub.shape else -1
            row.note += (f'; trajectory differs from the clean run: max |dx| {diff:.3g} (m, m/s), '
                         f'{steps_diff} steps with a different applied thrust, final error {np.linalg.norm(a[-1, :3]):.3g} m vs '
                         f'{np.linalg.norm(b[-1, :3]):.3g} m')
    return row


# --------------------------------------------------------------------------------------------
# cell 12: two graphs on one domain
def cell_same_domain(ctx: Ctx) -> Row:
    row = Row('second launch on the domain of a running one')
    n = 40000
    lease = pick_free_domain_id()
    try:
        a = ctx.launch('leo_mpc', '--duration', n * DT, '--domain-id', lease.domain_id, tag='first')
        ok = wait_stepping(a)
        b = ctx.launch('leo_mpc', '--duration', 600000, '--domain-id', lease.domain_id, tag='second')
        brc = b.wait(120)
        a_running = a.proc.poll() is None
        arc = a.wait()
    finally:
        lease.release()
    if not ok:
        row.fail('first plant never started stepping')
    judge_rc(row, brc, 2)
    err = b.stderr
    if not one_line(err):
        row.fail(f'second launch stderr is {len(err.strip().splitlines())} lines')
    if not a_running:
        row.fail('first run ended before the second was refused (test not meaningful)')
    sa = a.summary
    row.survived = 'first: yes' if survived(sa, n) else 'first: no'
    row.rc = f'second {brc}, first {arc}'
    row.expected = 'second 2, first 0'
    if arc != 0:
        row.fail(f'first run rc {arc}')
    if not survived(sa, n):
        row.fail('first run did not complete')
    row.lost = f"first: dropped_messages {sa['dropped_messages'] if sa else '?'}"
    b_nodes = (b.run_dir / 'logs').exists() and any((b.run_dir / 'logs').iterdir())
    if b_nodes:
        row.fail('second launch started nodes')
    row.note = f'second launch stderr: "{err.strip()[:140]}"'
    check_logs(row, a)
    check_logs(row, b)
    return row


# --------------------------------------------------------------------------------------------
# cells 13-14: damaged bag files
N_SMALL = 2000  # steps of the bag the damage cells record


def _record_small_bag(ctx: Ctx, n: int = N_SMALL) -> Path:
    bag = ctx.dir / 'bag'
    la = ctx.launch('leo_mpc', '--duration', n * DT, '--bag', bag, tag='record')
    rc = la.wait()
    if rc != 0:
        raise RuntimeError(f'recording the test bag failed (rc {rc}): {la.stderr.strip()[-200:]}')
    return bag


def chunk_data_ranges(path: Path) -> list[tuple[int, int]]:
    """(start, end) file offsets of the (compressed) records of every MCAP Chunk record."""
    data = path.read_bytes()
    off, out = 8, []
    while off + 9 <= len(data):
        op, length = data[off], struct.unpack_from('<Q', data, off + 1)[0]
        body = off + 9
        if op == 0x06:  # Chunk: 3*u64, u32 crc, string compression, u64-prefixed records
            p = body + 28
            clen = struct.unpack_from('<I', data, p)[0]
            p += 4 + clen
            rlen = struct.unpack_from('<Q', data, p)[0]
            out.append((p + 8, p + 8 + rlen))
        if op == 0x02:  # Footer
            break
        off = body + length
    return out


def _cli_inproc(argv: list[str]) -> tuple[int, str, str]:
    """``orbit-gnc ARGV`` in this process (50 bit flips x 2 commands in seconds, not minutes)."""
    from orbit_gnc.cli.main import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else 1
        except Exception as exc:  # noqa: BLE001 - a traceback in the CLI: report it
            import traceback
            traceback.print_exc()
            rc = f'exception {type(exc).__name__}'
    return rc, out.getvalue(), err.getvalue()


def cell_bag_bitflips(ctx: Ctx) -> Row:
    row = Row('50 single-bit flips in bag chunk data (one flip per copy)')
    bag = _record_small_bag(ctx)
    mcap = next(bag.glob('*.mcap'))
    ranges = chunk_data_ranges(mcap)
    base = {c: _cli_inproc(['bag', c, str(bag)] + (['--json'] if c == 'metrics' else []))
            for c in ('metrics', 'verify')}
    if base['metrics'][0] != 0 or base['verify'][0] != 0:
        row.fail(f"intact bag: metrics rc {base['metrics'][0]}, verify rc {base['verify'][0]}")
    total = sum(b - a for a, b in ranges)
    tally = {c: {'refused': 0, 'identical': 0, 'other': 0} for c in base}
    kinds: dict[str, int] = {}
    bad_examples = []
    original = mcap.read_bytes()
    for i in range(50):
        k = ctx.rng.randrange(total)
        for a, b in ranges:
            if k < b - a:
                pos = a + k
                break
            k -= b - a
        bit = ctx.rng.randrange(8)
        copy = ctx.dir / f'flip{i:02d}'
        copy.mkdir()
        shutil.copy(bag / 'metadata.yaml', copy / 'metadata.yaml')
        buf = bytearray(original)
        buf[pos] ^= 1 << bit
        (copy / mcap.name).write_bytes(buf)
        keep = False
        for c in base:
            rc, out, err = _cli_inproc(['bag', c, str(copy)] + (['--json'] if c == 'metrics' else []))
            b_rc, b_out, _ = base[c]
            out_n = out.replace(str(copy), str(bag))
            refused_line = rc == 1 and one_line(err) and not out.strip()
            corrupt_report = c == 'verify' and rc == 1 and ': CORRUPT' in out.split('\n', 1)[0]
            if refused_line or corrupt_report:
                tally[c]['refused'] += 1
                text = err if refused_line else out
                kind = ('CRC mismatch' if 'CRC mismatch' in text else
                        'undecompressible chunk' if 'decompression error' in text else
                        text.strip()[:60])
                kind += ' (CORRUPT report)' if corrupt_report else ' (one line)'
                kinds[f'{c}: {kind}'] = kinds.get(f'{c}: {kind}', 0) + 1
            elif rc == b_rc and out_n == b_out:
                tally[c]['identical'] += 1
            else:
                tally[c]['other'] += 1
                keep = True
                bad_examples.append(f'{c} flip {i} (byte {pos} bit {bit}): rc {rc}, '
                                    f'{(err or out).strip().splitlines()[:1]}')
                (copy / f'{c}.stdout').write_text(out)
                (copy / f'{c}.stderr').write_text(err)
        if not keep:
            shutil.rmtree(copy)
    row.survived = 'n/a'
    row.rc = ', '.join(f"{c}: {t['refused']} refused (rc 1), {t['identical']} identical, "
                       f"{t['other']} other" for c, t in tally.items())
    row.expected = 'each: rc 1 one line, or identical output'
    row.lost = 'n/a (no run)'
    if any(t['other'] for t in tally.values()):
        row.fail('a damaged bag gave different output without refusing')
    row.note = (f"{len(ranges)} chunks; refusals: {kinds}"
                + (f'; NOT AS EXPECTED: {bad_examples[:3]}' if bad_examples else ''))
    return row


def cell_bag_truncate(ctx: Ctx) -> Row:
    row = Row('bag file cut at 5 random offsets and inside its first chunk, then bag recover + '
              'bag verify')
    bag = _record_small_bag(ctx)
    mcap = next(bag.glob('*.mcap'))
    size = mcap.stat().st_size
    offsets = sorted(ctx.rng.randrange(4096, size) for _ in range(5))
    first = chunk_data_ranges(mcap)[0]
    offsets.append((first[0] + first[1]) // 2)   # and one cut inside the first chunk: nothing left
    results = []
    for i, off in enumerate(offsets):
        copy = ctx.dir / f'cut{i}'
        shutil.copytree(bag, copy)
        with open(copy / mcap.name, 'r+b') as fh:
            fh.truncate(off)
        rec = cli('bag', 'recover', copy)
        ver = cli('bag', 'verify', copy)
        missing = max([int(m.group(2)) for ln in ver.stdout.splitlines()
                       if (m := MISSING_RE.match(ln))] or [0])
        grid = re.search(r': (\d+) steps of [\d.]+ s \(([^)]*)\)', ver.stdout)
        states = re.search(r'^\s+/orbit/relative_state\s+\d+ messages, (\d+) stamps', ver.stdout, re.M)
        truly = N_SMALL + 1 - (int(states.group(1)) if states else 0)
        tb = 'Traceback' in rec.stderr + rec.stdout + ver.stderr + ver.stdout
        results.append((off, rec.returncode, ver.returncode, missing, tb,
                        f"{grid.group(1)} ({grid.group(2).replace('the ', '')})" if grid else '?', truly))
        if tb:
            row.fail(f'traceback at cut {off}')
        if ver.returncode == 0 and truly:
            row.fail(f'cut at {off}: verify says complete (rc 0) though {truly} of '
                     f'{N_SMALL + 1} states are lost')
        if ver.returncode not in (0, 3):
            row.fail(f'cut at {off}: verify rc {ver.returncode}: '
                     f'{(ver.stderr or ver.stdout).strip().splitlines()[:1]}')
    row.survived = 'n/a'
    row.rc = 'verify ' + ', '.join(str(r[2]) for r in results)
    row.expected = 'verify 0 or 3 each (0 only if nothing lost)'
    row.lost = ('steps missing after recovery, as verify reports them / truly (of the '
                f'{N_SMALL + 1:,} states recorded): '
                + ', '.join(f'{r[3]:,} / {r[6]:,}' for r in results))
    row.note = (f'{size} B file; cut at ' + ', '.join(
        f'{r[0]} (recover rc {r[1]}, verify grid {r[5]})' for r in results))
    under = [r for r in results if r[3] < r[6] and 'diagnostics' in r[5]]
    if under:
        row.note += (f'; {len(under)} of {len(results)}: verify took its step grid from the last '
                     f'surviving /diagnostics (stale after the cut) and under-reports the lost tail')
    return row


# --------------------------------------------------------------------------------------------
# cells 15-16: paths
def cell_unwritable_paths(ctx: Ctx) -> Row:
    row = Row('unwritable paths: --bag /proc/x/b, --run-dir /proc/x, experiment --out /proc/x')
    cases = [['launch', 'leo_mpc', '--duration', '6000', '--bag', '/proc/x/b'],
             ['launch', 'leo_mpc', '--duration', '6000', '--run-dir', '/proc/x'],
             ['experiment', 'leo', '--out', '/proc/x']]
    rcs, msgs = [], []
    for argv in cases:
        p = cli(*argv)
        rcs.append(p.returncode)
        msgs.append(p.stderr.strip())
        if p.returncode != 2:
            row.fail(f'{argv[0]} {argv[-2]}: rc {p.returncode}')
        if not one_line(p.stderr) or 'Traceback' in p.stderr:
            row.fail(f'{argv[0]} {argv[-2]}: stderr {len(p.stderr.strip().splitlines())} lines')
    row.survived = 'n/a'
    row.rc = ', '.join(map(str, rcs))
    row.expected = '2, 2, 2'
    row.lost = 'n/a (no run)'
    row.note = ' / '.join(f'"{m[:90]}"' for m in msgs)
    return row


def cell_full_disk(ctx: Ctx) -> Row:
    return _full_disk(ctx, composed=False)


def cell_full_disk_composed(ctx: Ctx) -> Row:
    return _full_disk(ctx, composed=True)


def _full_disk(ctx: Ctx, composed: bool) -> Row:
    row = Row('full disk: --bag on a 2 MiB tmpfs, lockstep' + (', --record-composed' if composed else ''))
    mnt = Path('/tmp/fm_tmpfs')
    mnt.mkdir(exist_ok=True)
    m = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=2m', 'tmpfs', str(mnt)],
                       capture_output=True, text=True)
    if m.returncode != 0:
        row.fail(f'cannot mount tmpfs: {m.stderr.strip()}')
        return row
    try:
        n = 20000   # ~7 MB of bag: the 2 MiB fill after ~6,000 steps
        bag = mnt / 'bag'
        la = ctx.launch('leo_mpc', '--duration', n * DT, '--bag', bag,
                        *(['--record-composed'] if composed else []))
        rc = la.wait(120)
        s = la.summary
        row.survived = 'yes' if survived(s, n) else 'no'
        judge_rc(row, rc, (3,) if composed else (3, 1))   # composed: the plant must run on
        err_lines = [ln for ln in la.stderr.splitlines() if ln.strip()]
        bag_lines = [ln for ln in err_lines if 'bag' in ln.lower() or 'space' in ln.lower()]
        rec_log = la.run_dir / 'logs' / f"{'orbit_sim_node' if composed else REC}.log"
        rec_tail = [ln for ln in rec_log.read_text(errors='replace').splitlines()
                    if 'space' in ln.lower() or 'error' in ln.lower() or 'ERROR' in ln][:2] \
            if rec_log.exists() else []
        vrc, verdict, missing = bag_verify(bag) if bag.exists() else (None, 'no bag', '-')
        row.lost = f'bag verify rc {vrc} ({verdict}): {missing}'
        row.note = (f"{summary_facts(s)}; launcher stderr {len(err_lines)} lines, about the bag: "
                    f"{bag_lines[:3]}; recorder log: {rec_tail}")
        check_logs(row, la)
    finally:
        subprocess.run(['umount', str(mnt)], capture_output=True)
        with contextlib.suppress(OSError):
            mnt.rmdir()
    return row


# --------------------------------------------------------------------------------------------
# cell 17: soak
def _rss_kb(pid: int) -> int | None:
    try:
        for ln in Path(f'/proc/{pid}/status').read_text().splitlines():
            if ln.startswith('VmRSS:'):
                return int(ln.split()[1])
    except OSError:
        return None
    return None


def cell_soak(ctx: Ctx) -> Row:
    n = ctx.opts.soak_steps
    # leo_mpc: the paper's LQR (leo_lqr) diverges and its chaser meets the ground at step
    # 9,814, where the plant stops the run (rc 1); the MPC stays physical for 1,000,000 steps.
    row = Row(f'soak: leo_mpc lockstep, {n:,} steps, plant RSS sampled every 1 s')
    la = ctx.launch('leo_mpc', '--duration', n * DT)
    if not wait_stepping(la, 120):
        row.fail('plant never started stepping')
    pids = node_pids(la.run_dir, PLANT)
    samples = []  # (t, rss kB)
    t0 = time.monotonic()
    while la.proc.poll() is None and pids:
        rss = _rss_kb(pids[0])
        if rss is None:
            break
        samples.append((time.monotonic() - t0, rss))
        time.sleep(1.0)
    rc = la.wait(3600)
    s = la.summary
    row.survived = 'yes' if survived(s, n) else 'no'
    judge_rc(row, rc, 0)
    if not survived(s, n):
        row.fail('run did not complete')
    res = load_result(la.run_dir) or {}
    rate = res.get('steps', 0) / res['stepping_wall_s'] if res.get('stepping_wall_s') else float('nan')
    if len(samples) >= 3:
        t_end = samples[-1][0]
        at10 = min(samples, key=lambda x: abs(x[0] - 0.1 * t_end))[1]
        at100 = samples[-1][1]
        ratio = at100 / at10
        peak = max(r for _, r in samples)
        row.note = (f'RSS {at10 / 1024:.1f} MiB at 10 %, {at100 / 1024:.1f} MiB at 100 % '
                    f'(ratio {ratio:.3f}, peak {peak / 1024:.1f} MiB, {len(samples)} samples); '
                    f'{rate:,.0f} steps/s; coast_steps {s["coast_steps"] if s else "?"}')
        if ratio > 1.10:
            row.fail(f'RSS grew by {100 * (ratio - 1):.0f} %')
    else:
        row.fail('too few RSS samples')
    if s:
        row.lost = f"dropped_messages {s['dropped_messages']} (no bag)"
        fe = s.get('final_position_error_m')
        row.note += f'; final position error {fe:.3g} m'
        cmds = res.get('commands', {}).get('position', {})
        rej = {k[9:]: v for k, v in cmds.items() if k.startswith('rejected_') and v}
        if rej:
            row.note += f'; rejected commands {rej}'
    check_logs(row, la)
    return row


CELLS = [
    ('ctrl_kill', cell_ctrl_kill),
    ('ctrl_kill_respawn', cell_ctrl_kill_respawn),
    ('ctrl_kill_rt', cell_ctrl_kill_rt),
    ('ctrl_kill_rt_respawn', cell_ctrl_kill_rt_respawn),
    ('recorder_kill', cell_recorder_kill),
    ('recorder_stop', cell_recorder_stop),
    ('launch_sigint', cell_launch_sigint),
    ('launch_sigterm', cell_launch_sigterm),
    ('launch_sigkill', cell_launch_sigkill),
    ('bad_commands', cell_bad_commands),
    ('intruder_valid', cell_intruder_valid),
    ('same_domain', cell_same_domain),
    ('bag_bitflips', cell_bag_bitflips),
    ('bag_truncate', cell_bag_truncate),
    ('unwritable_paths', cell_unwritable_paths),
    ('full_disk', cell_full_disk),
    ('full_disk_composed', cell_full_disk_composed),
    ('soak', cell_soak),
]


ABOUT = {
    'ctrl_kill': 'SIGKILL the controller, lockstep: rc 3, coasts, lost_nodes names it',
    'ctrl_kill_respawn': 'same with --respawn: rc 3, respawned, control resumes (recoveries >= 1)',
    'ctrl_kill_rt': 'SIGKILL the controller, --rate 6000 (100 steps/s): rc 3, coasts',
    'ctrl_kill_rt_respawn': 'same with --respawn: rc 3, respawned, thrust at the end',
    'recorder_kill': 'SIGKILL the recorder, --bag: rc 3, bag recovered, bag info rc 0',
    'recorder_stop': 'SIGSTOP the recorder 1 s, SIGCONT: rc 0, bag verify complete',
    'launch_sigint': 'SIGINT the launcher: rc 130, no node left, bag readable',
    'launch_sigterm': 'SIGTERM the launcher: rc 130, no node left, bag readable',
    'launch_sigkill': 'SIGKILL the launcher: nodes gone within 10 s, bag readable after recover',
    'bad_commands': 'intruder sends NaN / wrong-frame / malformed thrust: rc 3, intruder named, control resumes, no stale backlog',
    'intruder_valid': 'intruder sends valid stamp-0 thrust: rc 3, named, control resumes, no stale backlog; trajectory vs a clean run',
    'same_domain': 'second launch on a busy --domain-id: rc 2, one line; first run rc 0',
    'bag_bitflips': '50 one-bit flips in chunk data: metrics/verify refuse (rc 1) or same output',
    'bag_truncate': 'cut the .mcap at 5 random offsets + in chunk 0: recover, verify rc 0/3',
    'unwritable_paths': '--bag, --run-dir, experiment --out under /proc: rc 2, one line',
    'full_disk': '--bag on a 2 MiB tmpfs: survives, rc 3 or 1, no traceback',
    'full_disk_composed': 'same with --record-composed: the plant runs on to the end, rc 3, no traceback',
    'soak': 'leo_mpc for --soak-steps steps: rc 0, plant RSS flat, steps/s',
}


def _md(text) -> str:
    return str(text).replace('|', '\\|').replace('\n', ' ')


def table(rows: list[tuple[str, Row, float]]) -> str:
    head = ('| cell | fault | survived | messages lost | exit code | expected exit code | '
            'as expected | note |\n| --- | --- | --- | --- | --- | --- | --- | --- |')
    lines = [head]
    for name, r, wall in rows:
        verdict = 'yes' if r.ok else 'NO: ' + '; '.join(r.problems)
        lines.append('| ' + ' | '.join(_md(x) for x in (
            name, r.fault, r.survived, r.lost, r.rc, r.expected, verdict,
            f'{r.note} ({wall:.0f} s)')) + ' |')
    return '\n'.join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--only', action='append', metavar='NAME', help='run only this cell (repeatable)')
    ap.add_argument('--list', action='store_true', help='list the cells and exit')
    ap.add_argument('--soak-steps', type=int, default=1_000_000, metavar='N')
    ap.add_argument('--out', metavar='FILE', help='also write the markdown table here')
    ap.add_argument('--seed', type=int, default=1, help='seed of the bit flips and cut offsets')
    ap.add_argument('--keep', action='store_true', help='keep the scratch folder (logs, bags)')
    opts = ap.parse_args(argv)
    names = [n for n, _ in CELLS]
    if opts.list:
        for n, _ in CELLS:
            print(f'{n:<22} {ABOUT[n]}')
        return 0
    chosen = opts.only or names
    unknown = [n for n in chosen if n not in names]
    if unknown:
        print(f'fault_matrix: unknown cell(s) {unknown}; --list shows them', file=sys.stderr)
        return 2
    root = Path(tempfile.mkdtemp(prefix='fault_matrix_'))
    rows = []
    try:
        for name, func in CELLS:
            if name not in chosen:
                continue
            print(f'[{time.strftime("%H:%M:%S")}] {name} ...', file=sys.stderr, flush=True)
            ctx = Ctx(root, name, opts)
            t = time.monotonic()
            try:
                row = func(ctx)
            except Exception as exc:  # noqa: BLE001 - a broken cell is a failed cell, not the end
                row = Row(name)
                row.fail(f'cell error {type(exc).__name__}: {exc}')
            finally:
                ctx.cleanup()
            wall = time.monotonic() - t
            rows.append((name, row, wall))
            print(f'    {"ok" if row.ok else "NOT AS EXPECTED: " + "; ".join(row.problems)} '
                  f'({wall:.0f} s)', file=sys.stderr, flush=True)
    finally:
        if opts.keep:
            print(f'scratch kept in {root}', file=sys.stderr)
        else:
            shutil.rmtree(root, ignore_errors=True)
    md = table(rows)
    print(md)
    if opts.out:
        Path(opts.out).write_text(md + '\n', encoding='utf-8')
    return 0 if all(r.ok for _, r, _ in rows) else 1


if __name__ == '__main__':
    sys.exit(main())
