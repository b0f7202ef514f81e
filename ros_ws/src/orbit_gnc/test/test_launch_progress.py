"""launch shows a progress bar on simulated time on a terminal, and none with --quiet or in a pipe."""
import os
import pty
import select
import subprocess

import pytest

from orbit_gnc.graph.testing import bin_path

ARGS = ['launch', 'leo_lqr', '--rate', '2000', '--duration', '9000']
# Real time (the bar follows the simulated clock at the wall rate): on a loaded machine the
# plant may coast a step whose command came late, and the run ends degraded (3), not failed.
COMPLETED = (0, 3)


def _run_on_pty(args) -> tuple[int, str]:
    master, slave = pty.openpty()
    proc = subprocess.Popen([bin_path('orbit-gnc'), *args], stdin=slave, stdout=slave, stderr=slave,
                            close_fds=True)
    os.close(slave)
    out = b''
    while True:
        ready, _, _ = select.select([master], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(master, 4096)
            except OSError:   # the child closed the terminal
                break
            if not chunk:
                break
            out += chunk
        elif proc.poll() is not None:
            break
    os.close(master)
    return proc.wait(timeout=60), out.decode(errors='replace')


@pytest.mark.ros
def test_progress_bar_on_a_terminal_only():
    rc, out = _run_on_pty(ARGS)
    assert rc in COMPLETED, out
    assert 'simulated:' in out and '/9000' in out and 'sim s' in out
    rc, out = _run_on_pty([*ARGS, '--quiet'])
    assert rc in COMPLETED and 'simulated:' not in out, out
    piped = subprocess.run([bin_path('orbit-gnc'), *ARGS], capture_output=True, text=True, timeout=300)
    assert piped.returncode in COMPLETED and 'simulated:' not in piped.stderr + piped.stdout
